"""Timing, isolation and table helpers shared by the benchmarks."""

from __future__ import annotations

import multiprocessing as mp
import statistics
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from rich.console import Console
from rich.table import Table

#: wide enough for the tables when the output goes to a file or a pipe.
console = Console(width=None if sys.stdout.isatty() else 170)


@dataclass(frozen=True)
class Measured:
    """The median wall time of the repeats of one call, and what its last run returned."""

    seconds: float | None  # ``None`` when it failed or ran out of time
    value: Any = None
    note: str = ""

    @property
    def ok(self) -> bool:
        return self.seconds is not None


def _child(conn, fn: Callable[..., Any], args: tuple) -> None:
    try:
        start = time.perf_counter()
        value = fn(*args)
        conn.send((time.perf_counter() - start, value, ""))
    except Exception as exc:  # reported to the parent as a failed measurement
        conn.send((None, None, f"{type(exc).__name__}: {exc}"[:200]))


def run_isolated(fn: Callable[..., Any], *args: Any, timeout_s: float) -> Measured:
    """Run ``fn(*args)`` once in a forked child (modules loaded by the parent stay loaded);
    the time is measured inside the child, so fork cost is not counted. Past ``timeout_s``
    the child is killed."""
    parent, child = mp.get_context("fork").Pipe(duplex=False)
    proc = mp.get_context("fork").Process(target=_child, args=(child, fn, args), daemon=True)
    proc.start()
    child.close()
    if not parent.poll(timeout_s):
        proc.kill()
        proc.join()
        return Measured(None, note=f"timeout {timeout_s:g}s")
    seconds, value, note = parent.recv()
    proc.join()
    return Measured(seconds, value, note)


def median_of(repeats: int, measure: Callable[[], Measured], enough_s: float = 5.0) -> Measured:
    """Median time over ``repeats`` measurements; stops at the first failure, and after the
    first run when that alone took ``enough_s`` (slow peers are then timed once)."""
    times, last = [], Measured(None)
    for _ in range(repeats):
        last = measure()
        if not last.ok:
            return last
        times.append(last.seconds)
        if last.seconds >= enough_s:
            break
    return Measured(statistics.median(times), last.value, last.note)


def time_call(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Median wall time of ``fn()`` in this process over ``repeats`` calls (after one warm-up)."""
    value = fn()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times), value


def call_timings(fn: Callable[[], Any], calls: int, warmup: int = 5) -> list[float]:
    """The wall time of each of ``calls`` calls of ``fn()`` in this process, after ``warmup`` calls."""
    for _ in range(warmup):
        fn()
    out = []
    for _ in range(calls):
        start = time.perf_counter()
        fn()
        out.append(time.perf_counter() - start)
    return out


def fmt_s(seconds: float | None, note: str = "") -> str:
    if seconds is None:
        return note or "-"
    if seconds < 0.01:
        return f"{seconds * 1000:.2f} ms"
    return f"{seconds * 1000:.0f} ms" if seconds < 1 else f"{seconds:.2f} s"


def ratio(peer: float | None, ours: float | None) -> str:
    """How many times faster ours is than the peer (``peer / ours``)."""
    if peer is None or ours is None or ours <= 0:
        return "-"
    return f"{peer / ours:.1f}x"


def print_table(title: str, columns: list[str], rows: list[list[str]], caption: str = "") -> None:
    table = Table(title=title, caption=caption or None)
    for i, column in enumerate(columns):
        table.add_column(column, justify="left" if i == 0 else "right")
    for row in rows:
        table.add_row(*row)
    console.print(table)

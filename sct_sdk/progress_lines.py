"""Progress of the long commands: rich bars on a terminal, plain timestamped lines in a log.

On an interactive console :class:`ProgressLines` draws the transient rich bars the CLI has
always drawn.  Anywhere else (CI, ``sct run > log 2>&1``) it prints plain lines, each flushed
at once: one when a task starts, at most one per ``interval`` seconds while it advances, and
a last one when it finishes::

    [00:00:00] train:1-SFT: started
    [00:01:23] train:1-SFT  step 120/900  loss 0.412  elapsed 1m23s  eta 7m50s
    [00:09:13] train:1-SFT  step 900/900  loss 0.301  elapsed 9m13s
    [00:09:13] train:1-SFT: done

The bracket is the time since the display was made; the ETA comes from the rate since the
task's first update.  ``$SCT_PROGRESS_INTERVAL`` sets the interval (seconds, default 5;
0 prints every update).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from .errors import SctError

if TYPE_CHECKING:
    from rich.console import Console
    from rich.progress import Progress

DEFAULT_INTERVAL = 5.0
INTERVAL_ENV = "SCT_PROGRESS_INTERVAL"


def progress_interval() -> float:
    """Seconds between two plain lines of one task: ``$SCT_PROGRESS_INTERVAL``, else 5."""
    raw = os.environ.get(INTERVAL_ENV, "").strip()
    if not raw:
        return DEFAULT_INTERVAL
    try:
        value = float(raw)
    except ValueError:
        value = -1.0
    if not value >= 0:
        raise SctError(f"{INTERVAL_ENV}: expected a number of seconds >= 0, got '{raw}'")
    return value


def duration(seconds: float) -> str:
    """A duration as ``45s``, ``7m50s`` or ``2h05m09s``."""
    s = int(seconds)
    if s < 60:
        return f"{s}s"
    if s < 3600:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s // 3600}h{s % 3600 // 60:02d}m{s % 60:02d}s"


def clock_stamp(seconds: float) -> str:
    """``[hh:mm:ss]`` for a time since the start."""
    s = int(seconds)
    return f"[{s // 3600:02d}:{s % 3600 // 60:02d}:{s % 60:02d}]"


@dataclass
class _Task:
    """One running task: what its bar or its next line shows."""

    name: str
    total: int | None
    unit: str
    info: str
    started: float
    printed: float
    done: int = 0
    bar: int | None = None
    first: tuple[float, int] | None = None
    shown: tuple[int, str] | None = None


class ProgressLines:
    """Progress of named tasks on ``console``: rich bars if it is interactive, plain lines if not.

    Use it as a context manager around the work.  ``info=True`` gives the bars a column for the
    info text (plain lines always carry it); ``interval`` overrides ``$SCT_PROGRESS_INTERVAL``;
    ``clock`` (seconds, monotonic) is for tests.
    """

    def __init__(self, console: Console, *, info: bool = False, interval: float | None = None,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.console = console
        self.interval = progress_interval() if interval is None else interval
        self.clock = clock
        self.origin = clock()
        self.tasks: dict[str, _Task] = {}
        self.bars = _bars(console, info) if console.is_interactive else None
        self.live = False

    def __enter__(self) -> ProgressLines:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        """Stop the bars; in plain mode a task still running after a clean exit gets its finish line."""
        if self.bars is not None:
            if self.live:
                self.bars.stop()
        elif exc_type is None:
            for name in list(self.tasks):
                self.finish(name)

    def start(self, name: str, total: int | None = None, *, unit: str = "", info: str = "") -> None:
        """Start task ``name`` (``total`` None or 0: unknown); ``unit`` prefixes its count, e.g. ``step``."""
        now = self.clock()
        task = _Task(name, total or None, unit, info, started=now, printed=now)
        self.tasks[name] = task
        if self.bars is None:
            self._emit(f"{self._stamp(now)} {name}: started" + (f"  {self._count(task)}" if task.total else ""))
            return
        from rich.markup import escape

        if not self.live:
            self.bars.start()
            self.live = True
        task.bar = self.bars.add_task(escape(name), total=task.total, info=escape(info))

    def update(self, name: str, done: int, total: int | None = None, info: str | None = None) -> None:
        """Task ``name`` has ``done`` of ``total`` (None or 0: unchanged) done; ``info`` (None or
        empty: unchanged) is e.g. the loss.  A task not started yet starts here, so that an error
        found before any work is all a command prints."""
        if name not in self.tasks:
            self.start(name, total)
        task = self.tasks[name]
        now = self.clock()
        task.done = done
        task.total = total or task.total
        task.info = info or task.info
        if task.first is None:
            task.first = (now, done)
        if self.bars is not None:
            from rich.markup import escape

            self.bars.update(task.bar, completed=done, total=task.total, info=escape(task.info))
        elif now - task.printed >= self.interval:
            self._progress_line(task, now, eta=True)

    def finish(self, name: str, message: str = "done") -> None:
        """End task ``name`` and print ``name: message`` (a plain log first gets the last
        progress line if it was not shown).  Also prints that line for a name never started."""
        task = self.tasks.pop(name, None)
        if task is not None and self.bars is not None:
            self.bars.remove_task(task.bar)
        elif task is not None and task.first is not None and task.shown != (task.done, task.info):
            self._progress_line(task, self.clock(), eta=False)
        self.note(f"{name}: {message}")

    def note(self, text: str) -> None:
        """Print one message line (above the bars on a terminal, time-stamped in a log)."""
        if self.bars is not None:
            self.console.print(text, markup=False, highlight=False)
        else:
            self._emit(f"{self._stamp(self.clock())} {text}")

    def _progress_line(self, task: _Task, now: float, eta: bool) -> None:
        parts = [f"{self._stamp(now)} {task.name}", self._count(task)]
        if task.info:
            parts.append(task.info)
        parts.append(f"elapsed {duration(now - task.started)}")
        if eta and task.total and task.first is not None and task.done < task.total:
            since, base = task.first
            if task.done > base and now > since:
                parts.append(f"eta {duration((task.total - task.done) * (now - since) / (task.done - base))}")
        self._emit("  ".join(parts))
        task.printed, task.shown = now, (task.done, task.info)

    @staticmethod
    def _count(task: _Task) -> str:
        count = f"{task.done}/{task.total}" if task.total else str(task.done)
        return f"{task.unit} {count}" if task.unit else count

    def _stamp(self, now: float) -> str:
        return clock_stamp(now - self.origin)

    def _emit(self, line: str) -> None:
        self.console.print(line, markup=False, highlight=False, soft_wrap=True)
        self.console.file.flush()


def _bars(console: Console, info: bool) -> Progress:
    """The rich bars: name, bar, done/total, [info,] elapsed; gone when they stop."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    columns = [TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn()]
    if info:
        columns.append(TextColumn("{task.fields[info]}"))
    return Progress(*columns, TimeElapsedColumn(), console=console, transient=True)

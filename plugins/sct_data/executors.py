"""Where work units run: in this process, in local worker processes, or on a Ray cluster.

Each executor's ``submit(fn, *args)`` returns a ``concurrent.futures.Future``, so the build
loop is the same for all three; Ray does the distribution itself (``ray.remote`` tasks, whose
``ObjectRef.future()`` is such a future), there is no scheduler of our own.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any

from sct_sdk.errors import SctError

EXECUTORS = ("process", "ray")


class InlineExecutor:
    """Runs each unit at once in this process (one worker: no process start-up, easy debugging)."""

    workers = 1

    def submit(self, fn: Callable, *args: Any) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args))
        except Exception as exc:  # noqa: BLE001 - delivered through the future, as a pool would
            future.set_exception(exc)
        return future

    def shutdown(self) -> None:
        pass


class ProcessExecutor:
    """A ``concurrent.futures.ProcessPoolExecutor`` of ``workers`` processes."""

    def __init__(self, workers: int):
        self.workers = workers
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("fork" if "fork" in methods else "spawn")
        self.pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)

    def submit(self, fn: Callable, *args: Any) -> Future:
        return self.pool.submit(fn, *args)

    def shutdown(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


class RayExecutor:
    """Ray tasks: on the cluster at ``address`` (or ``RAY_ADDRESS``), else a local Ray instance
    with ``workers`` CPUs."""

    def __init__(self, workers: int, address: str | None = None):
        try:
            import ray
        except ImportError:
            raise SctError("the Ray executor needs Ray: pip install 'sct[ray]'") from None
        self.ray = ray
        self.started = not ray.is_initialized()
        if self.started:
            address = address or os.environ.get("RAY_ADDRESS")
            options = {} if address else {"num_cpus": workers, "include_dashboard": False}
            ray.init(address=address, log_to_driver=False, **options)
        self.workers = int(ray.cluster_resources().get("CPU", workers))
        self._remote: dict[Callable, Any] = {}

    def submit(self, fn: Callable, *args: Any) -> Future:
        if fn not in self._remote:
            self._remote[fn] = self.ray.remote(fn)
        return self._remote[fn].remote(*args).future()

    def shutdown(self) -> None:
        if self.started:
            self.ray.shutdown()


def make_executor(kind: str = "process", workers: int | None = None):
    """The executor called ``kind`` with ``workers`` workers (default: the CPU count)."""
    workers = workers or os.cpu_count() or 1
    if workers < 1:
        raise SctError("--workers must be at least 1")
    if kind == "process":
        return InlineExecutor() if workers == 1 else ProcessExecutor(workers)
    if kind == "ray":
        return RayExecutor(workers)
    raise SctError(f"unknown executor '{kind}' (available: {', '.join(EXECUTORS)})")

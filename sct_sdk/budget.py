"""One budget of time and memory that a whole run shares: parsing, grounding and search.

A :class:`Budget` holds a deadline (its start plus ``timeout_s``) and a memory limit in MiB.
The run names what it is doing with phases, and deep code asks the active budget, with no
argument, whether the run may go on::

    budget = Budget(timeout_s=30, memory_limit_mb=4096)
    with budget.phase("parsing"):
        task = sct.load_task(domain_file, problem_file)
    with budget.phase("grounding"):
        compiled = compile_task(task)       # its loops call sct_sdk.budget.check()

Past a limit :func:`check` raises :class:`LimitExceeded`, which names the limit, the
innermost phase and the seconds since the start: ``time limit during grounding after
30.0 s``, ``memory limit of 4096 MB during grounding (4113 MB in use)``.  A ``MemoryError``
inside a phase becomes the same ``LimitExceeded`` (status ``memory-limit``).

:func:`check` costs a context-variable read and one step of a counter when a budget is active (the
clock is read once per :data:`CHECK_EVERY` calls, the memory at most every
:data:`MEMORY_EVERY_S` seconds), and nothing more when none is: loops that run millions of
times may call it.  The active budget is per thread (and asyncio task); a new thread starts
with none.

Memory is the process's resident set (``/proc/self/statm``; the peak from ``getrusage``
where there is no ``/proc``), less ``memory_baseline_mb``: 0 counts the whole process (the
``sct solve`` command), the resident size at the start counts what the run adds (the
library's ``Sct.solve``).

:func:`backstops` is for a command's main program (``sct solve``): a ``SIGALRM`` timer that
stops even code that never calls :func:`check` shortly after the deadline or once the
memory is over the limit, and a soft ``RLIMIT_AS`` with generous headroom against a single
allocation too large to wait for the next check.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from itertools import cycle

from .errors import SctError

#: the statuses a limit ends a run with (the values of ``sct_sdk.planners.SolveStatus``)
TIMEOUT = "timeout"
MEMORY = "memory-limit"

#: :func:`check` reads the clock once per this many calls
CHECK_EVERY = 32
#: and the process's memory at most once per this many seconds
MEMORY_EVERY_S = 0.02

_MIB = 1024 * 1024
_clock = time.perf_counter


class LimitExceeded(SctError):
    """A run went past its time or memory limit; ``str()`` is the message for the user.

    ``status`` is ``"timeout"`` or ``"memory-limit"`` (``SolveStatus`` values), ``phase`` the
    innermost phase running when the limit was seen (``""`` outside every phase),
    ``elapsed_s`` the seconds since the budget started; for memory, ``limit_mb`` and
    ``used_mb`` (what counts against the limit).
    """

    exit_code = 3
    tool_kind = "limit"

    def __init__(self, status: str, phase: str, elapsed_s: float, *, limit_mb: int | None = None,
                 used_mb: float | None = None, detail: str = ""):
        self.status, self.phase, self.elapsed_s = status, phase, elapsed_s
        self.limit_mb, self.used_mb, self.detail = limit_mb, used_mb, detail
        super().__init__(self.message)

    @property
    def message(self) -> str:
        where = f" during {self.phase}" if self.phase else ""
        if self.status == TIMEOUT:
            return f"time limit{where} after {self.elapsed_s:.1f} s"
        what = "out of memory" if self.limit_mb is None else f"memory limit of {self.limit_mb} MB"
        if self.detail:
            return f"{what}{where} ({self.detail})"
        if self.used_mb is None:
            return f"{what}{where}"
        return f"{what}{where} ({self.used_mb:.0f} MB in use)"

    def __str__(self) -> str:
        return self.message

    def copy(self) -> LimitExceeded:
        """A fresh exception with the same fields (to raise again without a growing traceback)."""
        return LimitExceeded(self.status, self.phase, self.elapsed_s, limit_mb=self.limit_mb,
                             used_mb=self.used_mb, detail=self.detail)

    def to_dict(self) -> dict:
        return {"status": self.status, "phase": self.phase, "elapsed_s": round(self.elapsed_s, 3),
                "limit_mb": self.limit_mb, "used_mb": None if self.used_mb is None else round(self.used_mb, 1),
                "message": self.message}


# --- memory ----------------------------------------------------------------------------------
_statm: tuple[int, int] | None = None  # (pid, fd) of /proc/self/statm, opened once per process
_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def rss_mb() -> float:
    """The resident memory of this process in MiB (a few microseconds)."""
    global _statm
    pid = os.getpid()
    try:
        if _statm is None or _statm[0] != pid:  # a forked child must not read its parent's file
            _statm = (pid, os.open(f"/proc/{pid}/statm", os.O_RDONLY))
        return int(os.pread(_statm[1], 128, 0).split()[1]) * _PAGE / _MIB
    except (OSError, AttributeError, ValueError, IndexError):
        return peak_rss_mb()


def peak_rss_mb() -> float:
    """The peak resident memory of this process in MiB (0 where it cannot be read)."""
    try:
        import resource
    except ImportError:  # not on POSIX
        return 0.0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / _MIB if sys.platform == "darwin" else peak / 1024  # bytes on macOS, KiB elsewhere


def _address_space_mb() -> float | None:
    """The virtual size of this process in MiB (None without /proc)."""
    try:
        with open("/proc/self/statm", "rb") as f:
            return int(f.read().split()[0]) * _PAGE / _MIB
    except (OSError, ValueError, IndexError):
        return None


# --- the budget ------------------------------------------------------------------------------
class Budget:
    """A deadline and a memory limit for one run, and the phase it is in.

    ``timeout_s`` counts from ``started`` (a ``time.perf_counter()`` value; default: now);
    ``None`` leaves that limit off.  ``memory_limit_mb`` bounds the resident memory less
    ``memory_baseline_mb`` (0: the whole process).  One budget is meant for one thread.
    """

    def __init__(self, timeout_s: float | None = None, memory_limit_mb: int | None = None, *,
                 started: float | None = None, memory_baseline_mb: float = 0.0):
        self.started = _clock() if started is None else started
        self.timeout_s = timeout_s
        self.deadline = None if timeout_s is None else self.started + timeout_s
        self.memory_limit_mb = memory_limit_mb
        self.memory_baseline_mb = memory_baseline_mb
        #: the first limit the run went past (set before it is raised; stays set)
        self.stopped: LimitExceeded | None = None
        self._stopped_at = 0.0
        #: (name, backstop grace in seconds) of the phases running, innermost last; and the name
        #: of the phase that ended last: shared with the budgets ``narrowed`` makes of this one
        self._phases: list[tuple[str, float]] = []
        self._last_phase = [""]
        self._tick = cycle((False,) * (CHECK_EVERY - 1) + (True,)).__next__  # True once per CHECK_EVERY
        self._memory_checked = float("-inf")

    def __repr__(self) -> str:
        return (f"Budget(timeout_s={self.timeout_s!r}, memory_limit_mb={self.memory_limit_mb!r}, "
                f"phase={self.phase_name!r}, elapsed_s={self.elapsed():.3f})")

    # --- reading it --------------------------------------------------------------------------
    @property
    def phase_name(self) -> str:
        """The innermost phase running now (``""`` outside every phase)."""
        return self._phases[-1][0] if self._phases else ""

    @property
    def last_phase(self) -> str:
        """The phase that ended last (``""`` before any has)."""
        return self._last_phase[0]

    def elapsed(self) -> float:
        return _clock() - self.started

    def remaining(self) -> float | None:
        """Seconds left before the deadline (never negative); ``None`` without a time limit."""
        return None if self.deadline is None else max(0.0, self.deadline - _clock())

    def memory_used_mb(self) -> float:
        """The memory that counts against the limit, in MiB."""
        return rss_mb() - self.memory_baseline_mb

    def narrowed(self, timeout_s: float | None, memory_limit_mb: int | None) -> Budget:
        """This budget, or a tighter one with the same start and phases when ``timeout_s``
        (from now) or ``memory_limit_mb`` is tighter: a call inside a run keeps its own limits."""
        now = _clock()
        deadline = self.deadline
        if timeout_s is not None and (deadline is None or now + timeout_s < deadline):
            deadline = now + timeout_s
        memory = self.memory_limit_mb
        if memory_limit_mb is not None and (memory is None or memory_limit_mb < memory):
            memory = memory_limit_mb
        if deadline == self.deadline and memory == self.memory_limit_mb:
            return self
        inner = Budget(None if deadline is None else deadline - self.started, memory, started=self.started,
                       memory_baseline_mb=self.memory_baseline_mb)
        inner._phases, inner._last_phase = self._phases, self._last_phase
        return inner

    # --- checking it -------------------------------------------------------------------------
    def exceeded(self, memory: bool | None = None) -> LimitExceeded | None:
        """The limit the run is past now, if any (recorded in ``stopped``); raises nothing.
        ``memory``: whether to read the memory (default: when :data:`MEMORY_EVERY_S` passed
        since it was last read)."""
        if self.stopped is not None:
            return self.stopped
        now = _clock()
        if self.deadline is not None and now > self.deadline:
            return self._stop(LimitExceeded(TIMEOUT, self.phase_name, now - self.started))
        if memory is None:
            memory = now - self._memory_checked >= MEMORY_EVERY_S
        if memory and self.memory_limit_mb is not None:
            self._memory_checked = now
            used = self.memory_used_mb()
            if used > self.memory_limit_mb:
                return self._stop(LimitExceeded(MEMORY, self.phase_name, now - self.started,
                                                limit_mb=self.memory_limit_mb, used_mb=used))
        return None

    def check(self) -> None:
        """Raise :class:`LimitExceeded` when the run is past a limit (the clock and the memory
        are read on every call: :func:`check`, the module's function, is the cheap one)."""
        stop = self.exceeded(memory=True)
        if stop is not None:
            raise stop.copy()

    def _poll(self) -> None:
        stop = self.exceeded()
        if stop is not None:
            raise stop.copy()

    def _stop(self, exc: LimitExceeded) -> LimitExceeded:
        if self.stopped is None:
            self.stopped, self._stopped_at = exc, _clock()
        return self.stopped

    # --- using it ----------------------------------------------------------------------------
    @contextmanager
    def activate(self) -> Iterator[Budget]:
        """Make this the budget :func:`check` and :func:`current` see, inside the block."""
        token = _active.set(self)
        try:
            yield self
        finally:
            _active.reset(token)

    @contextmanager
    def phase(self, name: str, *, grace_s: float = 0.0) -> Iterator[Budget]:
        """Run the block as phase ``name`` of this budget (which it activates when another or
        none is active).  Entering past a limit raises at once, naming the phase that used it
        up; a ``MemoryError`` in the block becomes :class:`LimitExceeded`.  ``grace_s``: how
        much longer than usual the :func:`backstops` timer waits in this phase, for a phase
        that enforces the remaining time itself (a planner in a subprocess that it must kill)."""
        token = _active.set(self) if _active.get() is not self else None
        try:
            if self.stopped is not None:
                raise self.stopped.copy()
            if self.deadline is not None and _clock() > self.deadline:  # named for the phase that used it up
                raise self._stop(LimitExceeded(TIMEOUT, self._last_phase[0] or self.phase_name or name,
                                               self.elapsed())).copy()
            self._phases.append((name, grace_s))
            try:
                yield self
            except MemoryError:
                used = rss_mb() - self.memory_baseline_mb
                raise self._stop(LimitExceeded(MEMORY, name, self.elapsed(), limit_mb=self.memory_limit_mb,
                                               used_mb=used)).copy() from None
            finally:
                self._phases.pop()
                self._last_phase[0] = name
        finally:
            if token is not None:
                _active.reset(token)

    def backstop_grace(self) -> float:
        """Seconds past the deadline the :func:`backstops` timer waits before it interrupts."""
        base = 0.0 if self.timeout_s is None else min(1.0, max(0.1, 0.05 * self.timeout_s))
        return base + (self._phases[-1][1] if self._phases else 0.0)  # the innermost phase's grace


_active: ContextVar[Budget | None] = ContextVar("sct_budget", default=None)
_get_active = _active.get


def current() -> Budget | None:
    """The active budget of this thread (or asyncio task), if any."""
    return _active.get()


def check() -> None:
    """Raise :class:`LimitExceeded` when the active budget is past a limit; a no-op without
    one.  Cheap enough for inner loops: the clock is read once per :data:`CHECK_EVERY` calls."""
    budget = _get_active()
    if budget is not None and budget._tick():
        budget._poll()


# --- hard backstops for a command's main program ---------------------------------------------
#: the ``SIGALRM`` timer's period while it watches the memory, or waits out a phase's grace
BACKSTOP_PERIOD_S = 0.1
#: the soft address-space limit ``backstops`` sets: the current virtual size, plus the memory
#: limit, plus this share of it (at least ``ADDRESS_SPACE_MIN_HEADROOM_MB``); address space
#: runs well ahead of resident memory (thread stacks, allocator arenas, mapped libraries)
ADDRESS_SPACE_HEADROOM = 0.5
ADDRESS_SPACE_MIN_HEADROOM_MB = 1024


@contextmanager
def backstops(budget: Budget, *, address_space: bool = True) -> Iterator[Budget]:
    """Enforce ``budget`` on code that never calls :func:`check`, inside the block.

    A ``SIGALRM`` timer raises :class:`LimitExceeded` (naming the current phase) shortly past
    the deadline (:meth:`Budget.backstop_grace`) and, with a memory limit, when a periodic
    look finds the memory over it; it raises once, then again only if the run carries on a
    second later.  With a memory limit and ``address_space``, a soft ``RLIMIT_AS`` turns an
    allocation far beyond the limit into a ``MemoryError`` (which a phase reports as the
    memory limit); children inherit it as their soft limit and may raise it.

    For a process's main program only (``sct solve``): signal handlers and resource limits
    are process-wide; RLIMIT_AS in particular does not suit processes that run many threads
    or map large libraries (torch).  Off the main thread, or without ``setitimer``, the timer
    is left out.  Both are restored afterwards.
    """
    timer = (hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()
             and (budget.deadline is not None or budget.memory_limit_mb is not None))
    off = [False]  # set first thing on the way out: a late alarm then does nothing

    def on_alarm(signum, frame) -> None:
        now = _clock()
        if off[0]:
            return
        if budget.stopped is None:
            if budget.memory_limit_mb is not None:
                used = budget.memory_used_mb()
                if used > budget.memory_limit_mb:
                    budget._stop(LimitExceeded(MEMORY, budget.phase_name, now - budget.started,
                                               limit_mb=budget.memory_limit_mb, used_mb=used))
            if budget.stopped is None and budget.deadline is not None \
                    and now >= budget.deadline + budget.backstop_grace():
                budget._stop(LimitExceeded(TIMEOUT, budget.phase_name, now - budget.started))
            if budget.stopped is None:
                return
        elif now - budget._stopped_at < 1.0:
            return  # raised (here or by check()) a moment ago: let it unwind
        budget._stopped_at = now
        raise budget.stopped.copy()

    old_limit = old_handler = old_timer = None
    armed, armed_at = False, 0.0
    try:
        if address_space and budget.memory_limit_mb is not None:
            old_limit = _lower_address_space(budget)
        if timer:
            old_handler = signal.signal(signal.SIGALRM, on_alarm)
            armed, armed_at = True, _clock()
            first = BACKSTOP_PERIOD_S if budget.memory_limit_mb is not None else None
            if budget.deadline is not None:
                until = max(0.001, budget.deadline + budget.backstop_grace() - _clock())
                first = until if first is None else min(first, until)
            old_timer = signal.setitimer(signal.ITIMER_REAL, first, BACKSTOP_PERIOD_S)
        yield budget
    finally:
        try:
            off[0] = True
        finally:  # runs even when an alarm raised on the line above
            if armed:
                signal.setitimer(signal.ITIMER_REAL, 0)
                signal.signal(signal.SIGALRM, signal.SIG_DFL if old_handler is None else old_handler)
                if old_timer and old_timer[0] > 0:  # someone else's timer: give it back what is left
                    left = max(0.001, old_timer[0] - (_clock() - armed_at))
                    signal.setitimer(signal.ITIMER_REAL, left, old_timer[1])
            if old_limit is not None:
                import resource

                resource.setrlimit(resource.RLIMIT_AS, old_limit)


def _lower_address_space(budget: Budget) -> tuple[int, int] | None:
    """Set the soft RLIMIT_AS for ``budget``'s memory limit; the previous limits, or None
    when none was set (no ``resource``, no /proc, or a lower soft limit already)."""
    try:
        import resource
    except ImportError:
        return None
    size = _address_space_mb()
    if size is None:
        return None
    limit = budget.memory_limit_mb
    headroom = max(ADDRESS_SPACE_MIN_HEADROOM_MB, limit * ADDRESS_SPACE_HEADROOM)
    wanted = int((size + limit + headroom) * _MIB)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        wanted = min(wanted, hard)
    if soft != resource.RLIM_INFINITY and soft <= wanted:
        return None
    try:
        resource.setrlimit(resource.RLIMIT_AS, (wanted, hard))
    except (ValueError, OSError):
        return None
    return soft, hard

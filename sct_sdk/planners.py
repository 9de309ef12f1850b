"""The planner contract: what a planner plugin receives and what it returns."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol, runtime_checkable

from .budget import LimitExceeded
from .model import Plan, State, Step, Task


class SolveStatus(str, Enum):
    """How a planner call ended."""

    SOLVED = "solved"
    UNSOLVABLE = "unsolvable"  # proven: the search space was exhausted
    TIMEOUT = "timeout"
    MEMORY = "memory-limit"
    ERROR = "error"


@dataclass(frozen=True)
class DeadEnd:
    """A branch the search tried and abandoned before it reached the goal."""

    #: the decision point: index of the plan step whose state the branch left from.
    at_step: int
    #: the action that opened the branch.
    action: Step
    #: the state the branch reached when it was given up.
    state: State
    #: why the branch was abandoned (``"no applicable action"``, ``"relaxed goal unreachable"``, ...).
    reason: str


@dataclass(frozen=True)
class TraceStep:
    """One step of a plan as the search saw it."""

    state: State  # the state before the action
    action: Step
    alternatives: tuple[Step, ...] = ()  # other actions applicable in ``state``
    heuristic: float | None = None  # the heuristic value of ``state`` when it was expanded


@dataclass(frozen=True)
class SearchTrace:
    """Per plan step: the state, the alternatives, and the dead ends met on the way."""

    steps: tuple[TraceStep, ...]
    final_state: State
    dead_ends: tuple[DeadEnd, ...] = ()


@dataclass(frozen=True)
class SearchResult:
    """The outcome of one planner call."""

    status: SolveStatus
    planner: str
    plan: Plan | None = None
    cost: float | None = None
    expanded: int = 0
    generated: int = 0
    time_s: float = 0.0
    trace: SearchTrace | None = None
    #: further distinct plans when more than one was requested (``plans[0] == plan``).
    plans: tuple[Plan, ...] = ()
    #: planner-specific figures (heuristic evaluations, grounding time, ...).
    stats: dict = field(default_factory=dict)
    message: str = ""
    #: for a ``timeout`` or ``memory-limit``: the phase of the run the limit was met in
    #: (``parsing``, ``grounding``, ``search``, or ``planning`` for a planner that names none)
    phase: str | None = None

    @property
    def solved(self) -> bool:
        return self.status is SolveStatus.SOLVED


def limit_result(exc: LimitExceeded, planner: str, **fields) -> SearchResult:
    """The result of a run that ``exc`` stopped: its status, phase and message; ``time_s``
    defaults to the seconds since the run's budget started."""
    fields.setdefault("time_s", exc.elapsed_s)
    return SearchResult(SolveStatus(exc.status), planner, message=str(exc), phase=exc.phase or None, **fields)


@dataclass(frozen=True)
class SolveOptions:
    """What the caller asks of a planner."""

    optimal: bool = False
    #: seconds for the whole run: grounding and search (and parsing, when the caller's
    #: ``sct_sdk.budget.Budget`` started before it, as ``sct solve``'s does)
    timeout_s: float | None = 60.0
    #: MiB of memory the run may add to the process (the whole process under ``sct solve``)
    memory_limit_mb: int | None = None
    trace: bool = False
    n_plans: int = 1
    seed: int = 0


@runtime_checkable
class Planner(Protocol):
    """A planner plugin component (registered through ``sct_register_planners``)."""

    name: str
    #: whether ``SolveOptions.optimal`` is honoured (plans of minimal cost).
    supports_optimal: bool

    def solve(self, task: Task, options: SolveOptions) -> SearchResult: ...

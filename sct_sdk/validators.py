"""The validator contract: how a plan is judged against a task."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Protocol, runtime_checkable

from .model import Plan, State, Step, Task


class FailureKind(str, Enum):
    """Why a plan step could not be executed."""

    UNKNOWN_ACTION = "unknown-action"
    WRONG_ARITY = "wrong-arity"
    UNKNOWN_OBJECT = "unknown-object"
    TYPE_MISMATCH = "type-mismatch"
    PRECONDITION = "unsatisfied-precondition"
    UNDEFINED_VALUE = "undefined-value"  # an action cost whose function has no value in :init


@dataclass(frozen=True)
class StepFailure:
    """The first step of a plan that could not be applied."""

    index: int  # 0-based position in the plan
    action: Step
    kind: FailureKind
    reason: str  # one human-readable line
    #: the precondition literals that did not hold, in PDDL syntax.
    unsatisfied: tuple[str, ...] = ()

    def to_dict(self) -> dict:
        return {
            "index": self.index,
            "action": str(self.action),
            "kind": self.kind.value,
            "reason": self.reason,
            "unsatisfied": list(self.unsatisfied),
        }


@dataclass(frozen=True)
class ValidationResult:
    """Everything the evaluation metrics and the RL rewards need from one plan."""

    valid: bool  # every step was applicable
    goal_reached: bool  # the goal holds in the state after the last valid step
    steps: int  # number of steps in the plan
    executed: int  # steps applied before the first failure (== steps when valid)
    first_failure: StepFailure | None
    #: ``states[i]`` is the state before step ``i``; ``states[executed]`` the last one reached.
    states: tuple[State, ...]
    missing_goals: tuple[str, ...]  # goal literals that do not hold in the last state reached
    progress_score: float
    goal_fraction: float
    cost: float  # summed action cost of the executed steps (1 per step without action costs)

    @property
    def success(self) -> bool:
        """The paper's success: every step valid and the goal reached."""
        return self.valid and self.goal_reached

    @property
    def final_state(self) -> State:
        return self.states[-1]

    def to_dict(self) -> dict:
        """The JSON form used by ``sct validate --json``."""
        return {
            "valid": self.valid,
            "goal_reached": self.goal_reached,
            "success": self.success,
            "steps": self.steps,
            "executed": self.executed,
            "first_failure": self.first_failure.to_dict() if self.first_failure else None,
            "missing_goals": list(self.missing_goals),
            "progress_score": self.progress_score,
            "goal_fraction": self.goal_fraction,
            "cost": self.cost,
        }


@runtime_checkable
class Validator(Protocol):
    """A validator plugin component (registered through ``sct_register_validators``)."""

    name: str

    def validate(self, task: Task, plan: Plan) -> ValidationResult: ...


"""``countdown``: a chain-of-thought writer that counts down the goals a plan has left to reach."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.listformat import format_plan, format_step
from sct_sdk.model import Plan, State, Task
from sct_sdk.prompts import task_names

if TYPE_CHECKING:
    from sct_sdk import Sct


class CountdownCotWriter:
    """One line per step: the goal literals not yet true, then the action taken; the plan last,
    in ``<FINAL>`` and the paper's list format (what the rewards and the evaluation read back).

    It needs no search trace: the states come from replaying the plan with ``sct``'s validator.
    """

    name = "countdown"

    def __init__(self, sct: Sct):
        self.sct = sct

    def write(self, task: Task, plan: Plan, trace: Any = None) -> str:
        verdict = self.sct.validate(task, plan)
        if not verdict.success:
            raise SctError(f"countdown: the plan does not solve {task.problem.name}")
        names = task_names(task)
        lines = [f"{_left(task, state)} goals left: {format_step(step, names)}"
                 for state, step in zip(verdict.states, plan)]
        lines.append(f"{_left(task, verdict.final_state)} goals left")
        return "\n".join(lines) + f"\n<FINAL>{format_plan(plan, names)}</FINAL>"


def _left(task: Task, state: State) -> int:
    """How many goal literals of ``task`` do not hold in ``state``."""
    goal = task.problem.goal
    return sum(a not in state for a in goal.positive) + sum(a in state for a in goal.negative)

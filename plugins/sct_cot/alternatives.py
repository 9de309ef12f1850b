"""Why an applicable action was not taken: what it would do to the plan and the goal.

Each alternative ``b`` at step ``t`` is inserted before the plan's step ``t`` and the rest of
the plan is simulated from there, so every verdict names the concrete atom at stake.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from sct_sdk.model import Atom, Condition, State

from .actions import GroundStep


class VerdictKind(str, Enum):
    REVERSES = "reverses"  # returns to the state before the previous step
    UNDOES_GOAL = "undoes-goal"  # deletes a goal literal that holds
    BREAKS = "breaks"  # a later plan step is no longer applicable
    REDUNDANT = "redundant"  # the plan still works and reaches the goal: the action only lengthens it


@dataclass(frozen=True)
class Verdict:
    """Why ``action`` was not chosen; ``step`` is the plan step concerned (0-based)."""

    action: GroundStep
    kind: VerdictKind
    atoms: tuple[Atom, ...]
    step: int | None = None
    #: for ``BREAKS``: the failing literals are negative preconditions (they would be true).
    negated: bool = False
    #: a later index at which the plan itself takes this action, if any.
    later_in_plan: int | None = None


def judge(alternative: GroundStep, t: int, steps: list[GroundStep], states: list[State],
          goal: Condition) -> Verdict:
    """The verdict on taking ``alternative`` in ``states[t]`` before the plan's step ``t``."""
    here = states[t]
    later = next((j for j in range(t + 1, len(steps)) if steps[j].step == alternative.step), None)
    state = alternative.apply(here)
    if t > 0 and state == states[t - 1]:
        return Verdict(alternative, VerdictKind.REVERSES, (), t - 1, later_in_plan=later)
    undone = tuple(a for a in alternative.delete if a in here and a in goal.positive and a not in alternative.add)
    undone += tuple(a for a in alternative.add if a not in here and a in goal.negative)
    if undone:
        return Verdict(alternative, VerdictKind.UNDOES_GOAL, undone, later_in_plan=later)
    for j in range(t, len(steps)):
        failed = steps[j].unsatisfied(state)
        if failed:
            negated = all(n for _, n in failed)
            atoms = tuple(a for a, n in failed if n == negated)
            return Verdict(alternative, VerdictKind.BREAKS, atoms, j, negated, later)
        state = steps[j].apply(state)
    # the plan still runs; it still reaches the goal too, since the only literals the inserted
    # action can leave changed at the end are ones it flipped, and a flipped goal literal is UNDOES_GOAL
    fresh = tuple(a for a in alternative.add if a not in here) or alternative.add or alternative.delete
    return Verdict(alternative, VerdictKind.REDUNDANT, fresh, later_in_plan=later)

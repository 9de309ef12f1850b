"""Why an applicable action was not taken: what it would do to the plan and the goal.

Each alternative ``b`` at step ``t`` is inserted before the plan's step ``t`` and the rest of
the plan is simulated from there, so every verdict names the concrete atom at stake.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from typing import TYPE_CHECKING

from sct_sdk.model import Condition, Formula, State

from .actions import GroundStep

if TYPE_CHECKING:
    from .dynamics import Dynamics


class VerdictKind(str, Enum):
    REVERSES = "reverses"  # returns to the state before the previous step
    UNDOES_GOAL = "undoes-goal"  # deletes a goal literal that holds
    BREAKS = "breaks"  # a later plan step is no longer applicable
    REDUNDANT = "redundant"  # the plan still works and reaches the goal: the action only lengthens it
    #: (ADL) the plan still runs but ends short of the goal: later steps' conditional effects or
    #: derived atoms come out differently after the action
    MISSES_GOAL = "misses-goal"


@dataclass(frozen=True)
class Verdict:
    """Why ``action`` was not chosen; ``step`` is the plan step concerned (0-based)."""

    action: GroundStep
    kind: VerdictKind
    #: the atoms at stake; with ADL also formulas (a failing formula precondition or goal).
    atoms: tuple[Formula, ...]
    step: int | None = None
    #: for ``BREAKS``: the failing literals are negative preconditions (they would be true).
    negated: bool = False
    #: a later index at which the plan itself takes this action, if any.
    later_in_plan: int | None = None


def judge(alternative: GroundStep, t: int, steps: list[GroundStep], states: list[State],
          goal: Condition, dynamics: Dynamics | None = None) -> Verdict:
    """The verdict on taking ``alternative`` in ``states[t]`` before the plan's step ``t``;
    ``dynamics`` is the task's (needed for ADL: the steps' literals alone are STRIPS)."""
    here = states[t]
    later = next((j for j in range(t + 1, len(steps)) if steps[j].step == alternative.step), None)
    strips = dynamics is None or dynamics.strips and not goal.formulas
    apply = (lambda step, s: step.apply(s)) if dynamics is None else dynamics.apply  # noqa: E731
    unsatisfied = (lambda step, s: step.unsatisfied(s)) if dynamics is None else dynamics.unsatisfied  # noqa: E731
    state = apply(alternative, here)
    add, delete = (alternative.add, alternative.delete) if dynamics is None else dynamics.fired(alternative, here)
    if t > 0 and state == states[t - 1]:
        return Verdict(alternative, VerdictKind.REVERSES, (), t - 1, later_in_plan=later)
    if strips:
        undone: tuple[Formula, ...] = tuple(a for a in delete if a in here and a in goal.positive and a not in add)
        undone += tuple(a for a in add if a not in here and a in goal.negative)
    else:  # derived goal atoms and goal formulas change without being an effect
        undone = tuple(a for a in goal.positive if a in here and a not in state)
        undone += tuple(a for a in goal.negative if a not in here and a in state)
        undone += tuple(f for f in goal.formulas if dynamics.holds(f, here) and not dynamics.holds(f, state))
    if undone:
        return Verdict(alternative, VerdictKind.UNDOES_GOAL, undone, later_in_plan=later)
    for j in range(t, len(steps)):
        failed = unsatisfied(steps[j], state)
        if failed:
            negated = all(n for _, n in failed)
            atoms = tuple(a for a, n in failed if n == negated)
            return Verdict(alternative, VerdictKind.BREAKS, atoms, j, negated, later)
        state = apply(steps[j], state)
    # STRIPS: the plan still runs; it still reaches the goal too, since the only literals the inserted
    # action can leave changed at the end are ones it flipped, and a flipped goal literal is UNDOES_GOAL.
    # ADL: later steps' conditional effects and derived atoms may come out differently: check the goal.
    if not strips:
        missed = tuple(dynamics.goal_failures(state))
        if missed:
            return Verdict(alternative, VerdictKind.MISSES_GOAL, missed, later_in_plan=later)
    fresh = tuple(a for a in add if a not in here) or add or delete
    return Verdict(alternative, VerdictKind.REDUNDANT, fresh, later_in_plan=later)

"""Forced execution of a plan for the constraint cost C (paper eq. 3).

Unlike validation, which stops at the first invalid step, every step is judged: a step whose
preconditions fail in the current state counts one violation and its effects are applied
anyway, so the next step is judged against the state the plan intends; a step that names no
ground action of the domain also leaves the domain's states (``lam`` more) and changes nothing.
"""

from __future__ import annotations

from sct_validator.compiled import GroundAction
from sct_validator.validator import PlanValidator

from sct_sdk.model import Plan


def forced_cost(validator: PlanValidator, plan: Plan, lam: float) -> float:
    """``sum_t 1[prec(a_t) not in X_t] + lam * 1[not valid(X_t+1)]`` over every step of ``plan``."""
    compiled = validator.compiled
    cached = compiled.cache.get
    state = compiled.init
    cost = 0.0
    for step in plan.steps:
        action = cached((step.name, step.args)) or compiled.ground(step.name, step.args)
        if action.__class__ is not GroundAction:
            cost += 1.0 + lam
            continue
        if (
            action.static_failures
            or not action.pre <= state
            or not state.isdisjoint(action.neg)
        ):
            cost += 1.0
        state = (state - action.delete) | action.add
    return cost

"""Plan simulation: apply a plan step by step to a compiled task and score where it got."""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.metrics import GoalLiterals
from sct_sdk.model import Plan, Task
from sct_sdk.validators import FailureKind, StepFailure, ValidationResult

from .compiled import CompiledTask, GroundAction


@dataclass(frozen=True)
class ForcedReplay:
    """A plan replayed past its failing steps (:meth:`PlanValidator.replay`)."""

    steps: int  # number of steps in the plan
    violated: int  # steps that named a ground action whose preconditions failed (applied anyway)
    outside: int  # steps that named no ground action of the task (skipped: the state stayed)


class PlanValidator:
    """Validates plans of one task; compile once, then call ``validate`` as often as needed.

    Semantics are PDDL's (and VAL's): a step applies when its positive preconditions hold,
    its negative ones do not and its (in)equalities are true; the successor state is
    ``(state - delete) | add`` (an atom both deleted and added stays true).
    """

    def __init__(self, task: Task):
        self.compiled = CompiledTask(task)
        self.goal = GoalLiterals.of(self.compiled.goal)

    def validate(self, plan: Plan) -> ValidationResult:
        compiled = self.compiled
        cached = compiled.cache.get
        state = compiled.init
        states = [state]
        cost = 0.0
        failure = None
        for index, step in enumerate(plan.steps):
            action = cached((step.name, step.args)) or compiled.ground(step.name, step.args)
            if action.__class__ is not GroundAction:
                failure = StepFailure(index, step, action.kind, action.reason, action.unsatisfied)
                break
            if action.static_failures or not action.pre <= state or not state.isdisjoint(action.neg):
                unsatisfied = action.unsatisfied(state)
                reason = f"precondition of {step} not satisfied: {' '.join(unsatisfied)}"
                failure = StepFailure(index, step, FailureKind.PRECONDITION, reason, unsatisfied)
                break
            state = (state - action.delete) | action.add
            states.append(state)
            cost += action.cost
        goal = self.goal
        return ValidationResult(
            valid=failure is None,
            goal_reached=goal.reached(state),
            steps=len(plan.steps),
            executed=len(states) - 1,
            first_failure=failure,
            states=tuple(states),
            missing_goals=goal.missing(state),
            progress_score=goal.progress(state),
            goal_fraction=goal.fraction(state),
            cost=cost,
        )

    def replay(self, plan: Plan) -> ForcedReplay:
        """Forced execution: every step is judged against the state the plan intends.  A step
        whose preconditions fail counts a violation and its effects are applied anyway; a step
        that names no ground action (unknown action or object, wrong arity, type, cost) is
        counted and skipped."""
        compiled = self.compiled
        cached = compiled.cache.get
        state = compiled.init
        violated = outside = 0
        for step in plan.steps:
            action = cached((step.name, step.args)) or compiled.ground(step.name, step.args)
            if action.__class__ is not GroundAction:
                outside += 1
                continue
            if action.static_failures or not action.pre <= state or not state.isdisjoint(action.neg):
                violated += 1
            state = (state - action.delete) | action.add
        return ForcedReplay(len(plan.steps), violated, outside)

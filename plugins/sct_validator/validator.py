"""Plan simulation: apply a plan step by step to a compiled task and score where it got."""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.metrics import GoalLiterals
from sct_sdk.model import Plan, Task
from sct_sdk.validators import FailureKind, StepFailure, ValidationResult

from .compiled import AdlAction, CompiledTask, GroundAction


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

    ADL (a task with formula preconditions, conditional effects, derived predicates or a goal
    with formulas) goes through :meth:`_validate_adl`: a step applies when its whole
    precondition holds in the state closed under the axioms; its conditional effects fire on
    that state (the state before the step); the derived atoms are computed again after each
    step, and the goal is evaluated on the closed state.  The states reported in
    ``ValidationResult.states`` hold only basic atoms (derived atoms are a function of them).
    STRIPS tasks keep the set-only loop of :meth:`validate`.
    """

    def __init__(self, task: Task):
        self.compiled = CompiledTask(task)
        self.goal = GoalLiterals.of(self.compiled.goal, self.compiled.objects_of)

    def validate(self, plan: Plan) -> ValidationResult:
        if self.compiled.adl:
            return self._validate_adl(plan)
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
        return self._result(plan, failure, states, state, cost)

    def _validate_adl(self, plan: Plan) -> ValidationResult:
        compiled = self.compiled
        cached = compiled.cache.get
        objects_of = compiled.objects_of
        state = compiled.init
        full = compiled.derive(state)  # with the derived atoms: what conditions are evaluated on
        states = [state]
        cost = 0.0
        failure = None
        for index, step in enumerate(plan.steps):
            action = cached((step.name, step.args)) or compiled.ground(step.name, step.args)
            cls = action.__class__
            if cls is not GroundAction and cls is not AdlAction:
                failure = StepFailure(index, step, action.kind, action.reason, action.unsatisfied)
                break
            if cls is GroundAction:
                if action.static_failures or not action.pre <= full or not full.isdisjoint(action.neg):
                    unsatisfied = action.unsatisfied(full)
                    reason = f"precondition of {step} not satisfied: {' '.join(unsatisfied)}"
                    failure = StepFailure(index, step, FailureKind.PRECONDITION, reason, unsatisfied)
                    break
                add, delete = action.add, action.delete
            else:
                if not action.applicable(full, objects_of):
                    literals = action.unsatisfied(full)
                    formulas = action.unsatisfied_formulas(full, objects_of)
                    unsatisfied = literals + formulas
                    text = "; ".join(unsatisfied) if formulas else " ".join(unsatisfied)
                    reason = f"precondition of {step} not satisfied: {text}"
                    failure = StepFailure(index, step, FailureKind.PRECONDITION, reason, unsatisfied)
                    break
                add, delete = action.fired(full, objects_of, compiled.type_sets)
            state = (state - delete) | add
            full = compiled.derive(state)
            states.append(state)
            cost += action.cost
        return self._result(plan, failure, states, full, cost)

    def _result(self, plan: Plan, failure: StepFailure | None, states: list, final, cost: float) -> ValidationResult:
        """The result of a run that visited ``states`` and ended in ``final`` (with its derived
        atoms, where the domain has any: what the goal is judged on)."""
        goal = self.goal
        return ValidationResult(
            valid=failure is None,
            goal_reached=goal.reached(final),
            steps=len(plan.steps),
            executed=len(states) - 1,
            first_failure=failure,
            states=tuple(states),
            missing_goals=goal.missing(final),
            progress_score=goal.progress(final),
            goal_fraction=goal.fraction(final),
            cost=cost,
        )

    def replay(self, plan: Plan) -> ForcedReplay:
        """Forced execution: every step is judged against the state the plan intends.  A step
        whose preconditions fail counts a violation and its effects are applied anyway; a step
        that names no ground action (unknown action or object, wrong arity, type, cost) is
        counted and skipped."""
        if self.compiled.adl:
            return self._replay_adl(plan)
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

    def _replay_adl(self, plan: Plan) -> ForcedReplay:
        compiled = self.compiled
        cached = compiled.cache.get
        objects_of = compiled.objects_of
        state = compiled.init
        full = compiled.derive(state)
        violated = outside = 0
        for step in plan.steps:
            action = cached((step.name, step.args)) or compiled.ground(step.name, step.args)
            cls = action.__class__
            if cls is GroundAction:
                if action.static_failures or not action.pre <= full or not full.isdisjoint(action.neg):
                    violated += 1
                add, delete = action.add, action.delete
            elif cls is AdlAction:
                if not action.applicable(full, objects_of):
                    violated += 1
                add, delete = action.fired(full, objects_of, compiled.type_sets)
            else:
                outside += 1
                continue
            state = (state - delete) | add
            full = compiled.derive(state)
        return ForcedReplay(len(plan.steps), violated, outside)

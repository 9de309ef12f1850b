"""A plan checked and laid out for explanation: ground steps, states, causal links, search trace.

For an ADL task the states come from :class:`~.dynamics.Dynamics` (conditional effects as they
fire, the domain's derived atoms included in every state) and ``effects`` holds what each step
actually added and deleted; for STRIPS these are the schemas' effects.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from sct_sdk.errors import SctError
from sct_sdk.model import Atom, Condition, Formula, Plan, State, Task
from sct_sdk.planners import DeadEnd, SearchTrace

from .actions import GroundStep, ground, plan_trace, same_step
from .causal import Link, causal_links
from .dynamics import Dynamics


@dataclass(frozen=True)
class PlanStory:
    """Everything a writer needs about one solved problem; ``states[t]`` precedes step ``t``."""

    task: Task
    steps: list[GroundStep]
    states: list[State]
    links: list[Link]
    given_trace: SearchTrace | None = None
    #: per step, the atoms it added and deleted in its state (ADL: the conditional effects that fired).
    effects: list[tuple[tuple[Atom, ...], tuple[Atom, ...]]] = field(default_factory=list)
    #: how steps change states (made from ``task`` when not given).
    dynamics: Dynamics = field(default=None, compare=False, repr=False)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        if self.dynamics is None:
            object.__setattr__(self, "dynamics", Dynamics(self.task))

    @classmethod
    def of(cls, task: Task, plan: Plan, trace: SearchTrace | None = None) -> "PlanStory":
        """Simulate ``plan`` (it must be executable) and pair it with ``trace``, or with a trace
        computed from the plan when the planner gave none."""
        if trace is not None and (
            len(trace.steps) != len(plan) or not all(map(same_step, (s.action for s in trace.steps), plan))
        ):
            raise SctError("the search trace does not follow the plan it is given with")
        steps = [ground(task, s) for s in plan]
        dynamics = Dynamics(task)
        states: list[State] = [dynamics.initial()]
        effects = []
        for index, step in enumerate(steps):
            failed = dynamics.unsatisfied(step, states[-1])
            if failed:
                raise SctError(f"step {index + 1} {step.step} is not applicable: {failed[0][0]} "
                               f"{'holds' if failed[0][1] else 'does not hold'}")
            effects.append(dynamics.fired(step, states[-1]))
            states.append(dynamics.apply(step, states[-1]))
        links = causal_links(steps, states, task.problem.goal, None if dynamics.strips and not task.problem.goal.formulas
                             else dynamics.supports)
        return cls(task, steps, states, links, trace, effects, dynamics)

    @cached_property
    def trace(self) -> SearchTrace:
        """The planner's trace, else one computed from the plan (alternatives, no dead ends)."""
        if self.given_trace is not None:
            return self.given_trace
        return plan_trace(self.dynamics.compiled, [s.step for s in self.steps])

    @property
    def is_strips(self) -> bool:
        """True when the domain and the goal use nothing beyond STRIPS."""
        return not self.task.adl_features

    def effects_of(self, t: int) -> tuple[tuple[Atom, ...], tuple[Atom, ...]]:
        """What step ``t`` added and deleted (as it fired in ``states[t]``)."""
        if t < len(self.effects):
            return self.effects[t]
        return self.steps[t].add, self.steps[t].delete

    def effects_of_alternative(self, step: GroundStep, t: int) -> tuple[tuple[Atom, ...], tuple[Atom, ...]]:
        """What ``step`` would add and delete if taken in ``states[t]``."""
        return self.dynamics.fired(step, self.states[t])

    def derived_changes(self, t: int) -> tuple[list[Atom], list[Atom]]:
        """The derived atoms step ``t`` made true and those it made false (sorted)."""
        before, after = self.states[t], self.states[t + 1]
        derived = self.dynamics.derived
        return sorted(derived(after) - before), sorted(derived(before) - after)

    def goal_items(self, state: State) -> tuple[list[Formula], list[Formula]]:
        """The goal's literals and formulas that hold in ``state`` and those that do not, each in
        goal order; a negative literal is listed by its atom."""
        goal, holding, missing = self.goal, [], []
        for a in goal.positive:
            (holding if a in state else missing).append(a)
        for a in goal.negative:
            (missing if a in state else holding).append(a)
        for f in goal.formulas:
            (holding if self.dynamics.holds(f, state) else missing).append(f)
        return holding, missing

    def goals_left(self, state: State) -> int:
        """How many goal literals and formulas ``state`` does not satisfy."""
        return len(self.goal_items(state)[1])

    def basic(self, state: State) -> State:
        """``state`` without its derived atoms (as a search trace writes states)."""
        derived = self.dynamics.derived(state)
        return state - derived if derived else state

    @property
    def goal(self) -> Condition:
        return self.task.problem.goal

    @cached_property
    def fluent_predicates(self) -> frozenset[str]:
        from sct_sdk.grounding.reachability import fluent_predicates

        return fluent_predicates(self.task) | self.task.domain.derived

    def fluents(self, state: State) -> State:
        """The atoms of ``state`` some action can change (static facts left out; derived atoms
        are kept: they change with the others)."""
        return frozenset(a for a in state if a.predicate in self.fluent_predicates)

    @property
    def static_facts(self) -> State:
        """The atoms of the initial state that no action changes."""
        return self.states[0] - self.fluents(self.states[0])

    @cached_property
    def loops(self) -> list[tuple[int, int]]:
        """Runs of steps ``(first, last)`` after which the plan is back in the state before ``first``."""
        seen: dict[State, int] = {}
        out = []
        for index, state in enumerate(self.states):
            if state in seen:
                out.append((seen[state], index - 1))
            seen[state] = index
        return out

    def loop_of(self, t: int) -> tuple[int, int] | None:
        """The outermost loop that step ``t`` belongs to."""
        spans = [span for span in self.loops if span[0] <= t <= span[1]]
        return min(spans, key=lambda span: (span[0], -span[1])) if spans else None

    def dead_ends_at(self, t: int) -> list[DeadEnd]:
        return [d for d in self.trace.dead_ends if d.at_step == t]

    def heuristic(self, t: int) -> float | None:
        """The heuristic value the search gave the state before step ``t`` (None if unknown);
        0 for the goal state after the last step, as every goal-aware heuristic gives."""
        steps = self.trace.steps
        if t < len(steps):
            return steps[t].heuristic
        return 0.0 if steps and steps[-1].heuristic is not None else None

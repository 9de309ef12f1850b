"""A plan checked and laid out for explanation: ground steps, states, causal links, search trace."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

from sct_sdk.errors import SctError
from sct_sdk.model import Condition, Plan, State, Task
from sct_sdk.planners import DeadEnd, SearchTrace

from .actions import GroundStep, ground, plan_trace, same_step
from .causal import Link, causal_links


@dataclass(frozen=True)
class PlanStory:
    """Everything a writer needs about one solved problem; ``states[t]`` precedes step ``t``."""

    task: Task
    steps: list[GroundStep]
    states: list[State]
    links: list[Link]
    given_trace: SearchTrace | None = None

    @classmethod
    def of(cls, task: Task, plan: Plan, trace: SearchTrace | None = None) -> "PlanStory":
        """Simulate ``plan`` (it must be executable) and pair it with ``trace``, or with a trace
        computed from the plan when the planner gave none."""
        if trace is not None and (
            len(trace.steps) != len(plan) or not all(map(same_step, (s.action for s in trace.steps), plan))
        ):
            raise SctError("the search trace does not follow the plan it is given with")
        steps = [ground(task, s) for s in plan]
        states: list[State] = [frozenset(task.problem.init)]
        for index, step in enumerate(steps):
            failed = step.unsatisfied(states[-1])
            if failed:
                raise SctError(f"step {index + 1} {step.step} is not applicable: {failed[0][0]} "
                               f"{'holds' if failed[0][1] else 'does not hold'}")
            states.append(step.apply(states[-1]))
        return cls(task, steps, states, causal_links(steps, states, task.problem.goal), trace)

    @cached_property
    def trace(self) -> SearchTrace:
        """The planner's trace, else one computed from the plan (alternatives, no dead ends)."""
        if self.given_trace is not None:
            return self.given_trace
        from sct_sdk.grounding import compile_task

        return plan_trace(compile_task(self.task), [s.step for s in self.steps])

    @property
    def goal(self) -> Condition:
        return self.task.problem.goal

    @cached_property
    def fluent_predicates(self) -> frozenset[str]:
        from sct_sdk.grounding.reachability import fluent_predicates

        return fluent_predicates(self.task)

    def fluents(self, state: State) -> State:
        """The atoms of ``state`` some action can change (static facts left out)."""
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

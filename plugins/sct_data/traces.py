"""Plan traces (states and the other applicable actions) for certified plans, grounding once
per object set instead of once per problem.

The CoT writers compute such a trace themselves when given none, grounding every problem;
grounding is most of their cost on Blocksworld.  Relaxed reachability is monotone and
idempotent, so when a problem's initial fluents all lie in the reachable atoms of a task
grounded before (same domain, objects and static facts), every action applicable in a state
reachable from it is among that task's operators: the compiled task can be reused with the
new initial state.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from sct_sdk.model import Plan, Task
from sct_sdk.planners import SearchTrace


@dataclass
class PlanTracer:
    """Caches one compiled task (and successor generator) per domain, objects and static facts."""

    cache: dict = field(default_factory=dict)

    def _compiled(self, task: Task):
        from sct_sdk.grounding import SuccessorGenerator, compile_task
        from sct_sdk.grounding.reachability import fluent_predicates

        fluents = fluent_predicates(task)
        static = frozenset(a for a in task.problem.init if a.predicate not in fluents)
        key = (task.domain.name, tuple(sorted(task.objects.items())), static)
        cached = self.cache.get(key)
        if cached is not None:
            compiled, successors = cached
            dynamic = [a for a in task.problem.init if a.predicate in fluents]
            if all(compiled.atom_index(a) is not None for a in dynamic):
                return replace(compiled, init=compiled.from_atoms(dynamic)), successors
        compiled = compile_task(task)
        successors = SuccessorGenerator(compiled)
        self.cache[key] = (compiled, successors)
        return compiled, successors

    def trace(self, task: Task, plan: Plan) -> SearchTrace:
        """``sct_cot.plan_trace`` of ``plan`` on the cached compiled form of ``task``."""
        from sct_cot import plan_trace

        compiled, successors = self._compiled(task)
        return plan_trace(compiled, plan, successors)

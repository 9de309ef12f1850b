"""``breadth-first``: blind breadth-first search over the SDK's compiled task, optimal in plan length."""

from __future__ import annotations

import time
from collections import deque

from sct_sdk.errors import SctError
from sct_sdk.grounding import CompiledTask, SuccessorGenerator, compile_task
from sct_sdk.model import Plan, Task
from sct_sdk.planners import SearchResult, SearchTrace, SolveOptions, SolveStatus, TraceStep

#: check the clock once per this many expansions
_CLOCK_EVERY = 256


class BreadthFirstPlanner:
    """Blind breadth-first search.

    It finds a shortest plan, which is a cheapest one when every action costs 1; asked for
    ``optimal=True`` on a task with other costs it refuses instead of pretending.  The time
    limit applies to the search (grounding comes first and is not interrupted); one plan is
    returned whatever ``n_plans`` asks, and ``memory_limit_mb`` is not enforced.
    """

    name = "breadth-first"
    supports_optimal = True

    def solve(self, task: Task, options: SolveOptions) -> SearchResult:
        start = time.perf_counter()
        try:
            compiled = compile_task(task)
        except SctError as exc:
            return self._result(SolveStatus.ERROR, start, message=str(exc))
        if options.optimal and not compiled.unit_cost:
            return self._result(SolveStatus.ERROR, start, message=(
                "breadth-first is optimal only for unit costs; this task has other action costs"))
        deadline = None if options.timeout_s is None else start + options.timeout_s
        successors = SuccessorGenerator(compiled)
        parent: dict[int, tuple[int, int] | None] = {compiled.init: None}  # state -> (previous state, operator)
        frontier = deque([compiled.init])
        expanded = 0
        found = compiled.init if compiled.is_goal(compiled.init) else None
        while frontier and found is None and compiled.goal_reachable:
            if deadline is not None and expanded % _CLOCK_EVERY == 0 and time.perf_counter() > deadline:
                return self._result(SolveStatus.TIMEOUT, start, expanded, len(parent))
            state = frontier.popleft()
            expanded += 1
            for op in successors.applicable(state):
                child = compiled.apply(op, state)
                if child in parent:
                    continue
                parent[child] = (state, op)
                if compiled.is_goal(child):
                    found = child
                    break
                frontier.append(child)
        if found is None:
            return self._result(SolveStatus.UNSOLVABLE, start, expanded, len(parent),
                                message="no reachable state satisfies the goal")
        path = _path(parent, found)
        plan = Plan(tuple(compiled.steps[op] for _, op in path))
        trace = _trace(compiled, successors, path, found) if options.trace else None
        return self._result(SolveStatus.SOLVED, start, expanded, len(parent), plan=plan,
                            cost=sum(compiled.cost[op] for _, op in path), trace=trace)

    def _result(self, status: SolveStatus, start: float, expanded: int = 0, generated: int = 0,
                **fields) -> SearchResult:
        plan = fields.get("plan")
        return SearchResult(status=status, planner=self.name, expanded=expanded, generated=generated,
                            time_s=time.perf_counter() - start, plans=(plan,) if plan else (), **fields)


def _path(parent: dict[int, tuple[int, int] | None], goal_state: int) -> list[tuple[int, int]]:
    """The (state before, operator) pairs from the initial state to ``goal_state``."""
    path = []
    link = parent[goal_state]
    while link is not None:
        path.append(link)
        link = parent[link[0]]
    return path[::-1]


def _trace(compiled: CompiledTask, successors: SuccessorGenerator, path: list[tuple[int, int]],
           final: int) -> SearchTrace:
    """Per plan step, the state and the other actions that were applicable in it."""
    steps = tuple(
        TraceStep(compiled.to_state(state), compiled.steps[op],
                  tuple(compiled.steps[o] for o in successors.applicable(state) if o != op))
        for state, op in path
    )
    return SearchTrace(steps, compiled.to_state(final))

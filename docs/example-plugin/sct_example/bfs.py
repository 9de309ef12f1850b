"""``breadth-first``: blind breadth-first search, optimal in plan length."""

from __future__ import annotations

import time
from collections import deque

from sct_sdk.model import Plan, State, Task
from sct_sdk.planners import SearchResult, SearchTrace, SolveOptions, SolveStatus, TraceStep

from .grounding import GroundAction, ground_actions, holds

#: check the clock once per this many expansions
_CLOCK_EVERY = 256


class BreadthFirstPlanner:
    """Blind breadth-first search over the ground task.

    It finds a shortest plan, which is a cheapest one when every action costs 1; with
    ``optimal=True`` on a domain with action costs it refuses instead of pretending.
    """

    name = "breadth-first"
    supports_optimal = True

    def solve(self, task: Task, options: SolveOptions) -> SearchResult:
        start = time.perf_counter()
        if options.optimal and task.domain.has_action_costs:
            return self._result(SolveStatus.ERROR, start, message=(
                "breadth-first is optimal only for unit costs; this domain has action costs"))
        try:
            actions = ground_actions(task)
        except ValueError as exc:
            return self._result(SolveStatus.ERROR, start, message=str(exc))
        deadline = None if options.timeout_s is None else start + options.timeout_s
        goal = task.problem.goal
        init: State = task.problem.init
        parent: dict[State, tuple[State, GroundAction] | None] = {init: None}
        frontier: deque[State] = deque([init])
        expanded = 0
        found = init if holds(goal, init) else None
        while frontier and found is None:
            if deadline is not None and expanded % _CLOCK_EVERY == 0 and time.perf_counter() > deadline:
                return self._result(SolveStatus.TIMEOUT, start, expanded, len(parent), len(actions))
            state = frontier.popleft()
            expanded += 1
            for action in actions:
                if not action.applicable(state):
                    continue
                child = action.apply(state)
                if child in parent:
                    continue
                parent[child] = (state, action)
                if holds(goal, child):
                    found = child
                    break
                frontier.append(child)
        if found is None:
            return self._result(SolveStatus.UNSOLVABLE, start, expanded, len(parent), len(actions),
                                message="the reachable state space holds no goal state")
        path = _path(parent, found)
        plan = Plan(tuple(a.step for _, a in path))
        trace = _trace(path, found, actions) if options.trace else None
        return self._result(SolveStatus.SOLVED, start, expanded, len(parent), len(actions), plan=plan,
                            cost=sum(a.cost for _, a in path), trace=trace)

    def _result(self, status: SolveStatus, start: float, expanded: int = 0, generated: int = 0,
                ground: int = 0, **fields) -> SearchResult:
        plan = fields.get("plan")
        return SearchResult(status=status, planner=self.name, expanded=expanded, generated=generated,
                            time_s=time.perf_counter() - start, plans=(plan,) if plan else (),
                            stats={"ground_actions": ground}, **fields)


def _path(parent: dict[State, tuple[State, GroundAction] | None], goal_state: State) -> list[tuple[State, GroundAction]]:
    """The (state before, action) pairs from the initial state to ``goal_state``."""
    path = []
    link = parent[goal_state]
    while link is not None:
        path.append(link)
        link = parent[link[0]]
    return path[::-1]


def _trace(path: list[tuple[State, GroundAction]], final: State, actions: list[GroundAction]) -> SearchTrace:
    """Per plan step, the state and the other actions that were applicable in it."""
    steps = tuple(
        TraceStep(state, action.step, tuple(a.step for a in actions if a is not action and a.applicable(state)))
        for state, action in path
    )
    return SearchTrace(steps, final)

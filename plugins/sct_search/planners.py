"""The ``gbfs`` and ``astar`` planners: ground once, search, report a :class:`SearchResult`."""

from __future__ import annotations

import random
import time
from dataclasses import replace

from sct_sdk.budget import Budget, LimitExceeded, rss_mb
from sct_sdk.budget import current as current_budget
from sct_sdk.errors import SctError
from sct_sdk.grounding import CompiledTask, SuccessorGenerator, compile_task
from sct_sdk.model import Plan, Task
from sct_sdk.planners import SearchResult, SolveOptions, SolveStatus, limit_result

from .astar import astar
from .elimination import eliminate_actions
from .heuristics import RelaxedExploration
from .landmarks import LandmarkCount, find_landmarks
from .lazy_gbfs import lazy_gbfs
from .limits import Limits
from .lmcut import LmCut
from .space import Outcome
from .trace import build_trace

#: extra randomised runs allowed per further plan asked for with ``n_plans``.
ATTEMPTS_PER_PLAN = 4
#: a lookahead plan longer than this many times hFF of the initial state is a detour the
#: relaxed plans led into (ged: 1,659 steps where 74 do): a search without lookahead, storing
#: at most as many states, is tried too, and the shorter plan kept
DETOUR_FACTOR = 2


def _shuffled_rank(n_operators: int, seed: int, attempt: int) -> list[int]:
    order = list(range(n_operators))
    random.Random(f"{seed}:{attempt}").shuffle(order)
    rank = [0] * n_operators
    for position, op in enumerate(order):
        rank[op] = position
    return rank


def _plan_of(task: CompiledTask, ops: list[int]) -> tuple[Plan, float]:
    return Plan(tuple(task.steps[o] for o in ops)), float(sum(task.cost[o] for o in ops))


class LamaSearch:
    """Lazy GBFS with hFF, the landmark count and relaxed-plan lookahead; landmarks are found
    once per task, and each plan found is shortened by greedy action elimination.  A plan more
    than ``DETOUR_FACTOR`` times hFF(init) long gets a second search without lookahead, within
    the stored states of the first; the shorter plan is kept."""

    def __init__(self, task: CompiledTask, successors: SuccessorGenerator, stats: dict):
        self.task, self.successors = task, successors
        self.relaxed = RelaxedExploration(task)
        started = time.perf_counter()
        landmarks = find_landmarks(task, self.relaxed)
        stats.update(landmarks=landmarks.count, landmarks_s=time.perf_counter() - started)
        self.landmarks = LandmarkCount(landmarks)

    @property
    def evaluations(self) -> int:
        return self.relaxed.evaluations

    def run(self, limits: Limits, rank: list[int] | None = None) -> Outcome:
        """Search; the reordered runs for ``n_plans`` (a ``rank``) go without lookahead, which
        would follow the same relaxed plans whatever the order."""
        if rank is not None:
            return lazy_gbfs(self.task, self.successors, self.relaxed, limits, rank, self.landmarks)
        first = lazy_gbfs(self.task, self.successors, self.relaxed, limits, None, self.landmarks, lookahead=True)
        if first.goal is None:
            return first
        first.plan = self.plan(first)
        initial_h = first.space.h[0]  # None: the initial state is a goal
        if initial_h is None or len(first.plan) <= DETOUR_FACTOR * initial_h:
            return first
        second = lazy_gbfs(self.task, self.successors, self.relaxed, limits.capped(len(first.space.bits)),
                           None, self.landmarks)
        if second.goal is not None:
            second.plan = self.plan(second)
        chosen = first if second.goal is None or len(first.plan) <= len(second.plan) else second
        return replace(chosen, expanded=first.expanded + second.expanded, generated=first.generated + second.generated)

    def plan(self, outcome: Outcome) -> list[int]:
        """The operators of the plan ``outcome`` found, after action elimination."""
        if outcome.plan is not None:
            return outcome.plan
        space = outcome.space
        return eliminate_actions(self.task, space.operators(space.path(outcome.goal)))

    def evaluate(self, state: int) -> float:
        return self.relaxed.ff(state)


class AstarSearch:
    """A* with LM-cut."""

    def __init__(self, task: CompiledTask, successors: SuccessorGenerator, stats: dict):
        self.task, self.successors = task, successors
        self.lmcut = LmCut(task, RelaxedExploration(task))

    @property
    def evaluations(self) -> int:
        return self.lmcut.evaluations

    def run(self, limits: Limits, rank: list[int] | None = None) -> Outcome:
        return astar(self.task, self.successors, self.lmcut, limits, rank)

    def plan(self, outcome: Outcome) -> list[int]:
        """The operators of the (optimal) plan ``outcome`` found."""
        space = outcome.space
        return space.operators(space.path(outcome.goal))

    def evaluate(self, state: int) -> float:
        return self.lmcut(state)


def run_planner(name: str, make_search: type[LamaSearch | AstarSearch], task: Task,
                options: SolveOptions) -> SearchResult:
    """Compile ``task``, run its search (again with shuffled tie-breaking for ``n_plans``),
    within the run's budget (``Sct.solve`` activates it; called directly, one from
    ``options``): phase ``grounding``, then ``search``."""
    started = time.perf_counter()
    budget = current_budget() or Budget(options.timeout_s, options.memory_limit_mb, started=started,
                                        memory_baseline_mb=rss_mb())
    try:
        with budget.phase("grounding"):
            try:
                compiled = compile_task(task)
            except LimitExceeded:
                raise
            except SctError as exc:
                return SearchResult(SolveStatus.ERROR, name, time_s=time.perf_counter() - started, message=str(exc))
        with budget.phase("search"):
            return _search(name, make_search, compiled, options, budget, started)
    except LimitExceeded as exc:
        return limit_result(exc, name, time_s=time.perf_counter() - started)


def _search(name: str, make_search: type[LamaSearch | AstarSearch], compiled: CompiledTask,
            options: SolveOptions, budget: Budget, started: float) -> SearchResult:
    stats = {"grounding_s": compiled.stats["grounding_s"], "operators": compiled.n_operators,
             "atoms": len(compiled.atoms)}

    def result(status: SolveStatus, message: str = "", **fields) -> SearchResult:
        stats["search_s"] = time.perf_counter() - started - stats["grounding_s"] - stats.get("landmarks_s", 0.0)
        return SearchResult(status, name, time_s=time.perf_counter() - started, stats=stats,
                            message=message, **fields)

    if not compiled.goal_reachable:
        return result(SolveStatus.UNSOLVABLE, "the goal is unreachable even ignoring delete effects")
    successors = SuccessorGenerator(compiled)
    limits = Limits(options.timeout_s, options.memory_limit_mb, len(compiled.atoms), started, budget)
    search = make_search(compiled, successors, stats)
    outcome = search.run(limits)
    stats["evaluations"] = search.evaluations
    if outcome.stopped:
        return result(outcome.stopped.status, outcome.stopped.message, expanded=outcome.expanded,
                      generated=outcome.generated, phase=outcome.stopped.phase)
    if outcome.goal is None:
        return result(SolveStatus.UNSOLVABLE, "the reachable state space holds no goal state",
                      expanded=outcome.expanded, generated=outcome.generated)
    ops = search.plan(outcome)
    plan, cost = _plan_of(compiled, ops)
    trace = build_trace(compiled, successors, outcome.space, ops, search.evaluate) if options.trace else None
    plans = [plan]
    seen = {plan.steps}
    attempt = 0
    while len(plans) < options.n_plans and attempt < ATTEMPTS_PER_PLAN * options.n_plans:
        attempt += 1
        rank = _shuffled_rank(compiled.n_operators, options.seed, attempt)
        extra = search.run(limits, rank)
        if extra.stopped:
            break
        if extra.goal is not None:
            other = _plan_of(compiled, search.plan(extra))[0]
            if other.steps not in seen:
                seen.add(other.steps)
                plans.append(other)
    stats.update(evaluations=search.evaluations, runs=attempt + 1)
    message = "" if len(plans) >= options.n_plans else f"found {len(plans)} distinct plans of {options.n_plans}"
    return result(SolveStatus.SOLVED, message, plan=plan, cost=cost, expanded=outcome.expanded,
                  generated=outcome.generated, trace=trace, plans=tuple(plans))


class AstarPlanner:
    """Optimal: A* with the admissible LM-cut heuristic; respects action costs."""

    name = "astar"
    supports_optimal = True

    def solve(self, task: Task, options: SolveOptions) -> SearchResult:
        return run_planner(self.name, AstarSearch, task, options)


class GbfsPlanner:
    """Satisficing: lazy greedy best-first search with hFF, landmarks and preferred operators
    (LAMA-style), relaxed-plan lookahead, and greedy action elimination of the plan found.
    With ``SolveOptions(optimal=True)`` it runs A* instead (optimal plans)."""

    name = "gbfs"
    supports_optimal = True

    def solve(self, task: Task, options: SolveOptions) -> SearchResult:
        return run_planner(self.name, AstarSearch if options.optimal else LamaSearch, task, options)

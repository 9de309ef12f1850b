"""Relaxed-plan lookahead and greedy action elimination in the gbfs planner (issue 13)."""

from __future__ import annotations

import pytest
from sct_search.elimination import eliminate_actions
from sct_search.heuristics import RelaxedExploration
from sct_search.lookahead import relaxed_plan_lookahead
from sct_suites import random_blocks

from sct_sdk import Sct
from sct_sdk.grounding import compile_task
from sct_sdk.model import Plan, Task

from . import lifted_reference as ref
from .conftest import IPC_CORPUS as CORPUS

#: probBLOCKS-4-2: Fast Downward's plan, and the same with a detour (pick-up a, put-down a).
PLAN_4_2 = Plan.of([s.split() for s in (
    "unstack c b", "stack c d", "pick-up b", "stack b c", "pick-up a", "stack a b")])
DETOUR_PLAN = Plan.of([s.split() for s in (
    "unstack c b", "stack c d", "pick-up a", "put-down a", "pick-up b", "stack b c", "pick-up a", "stack a b")])


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


@pytest.fixture(scope="module")
def blocks_4_2(sct) -> Task:
    return sct.load_task(CORPUS / "blocks/domain.pddl", CORPUS / "blocks/probBLOCKS-4-2.pddl")


def random_task(sct: Sct, n_blocks: int, seed: int) -> Task:
    domain = sct.parse_domain(random_blocks.DOMAIN)
    return Task(domain, sct.parse_problem(random_blocks.problem_text(n_blocks, seed), domain))


def ops_of(compiled, plan: Plan) -> list[int]:
    return [compiled.operator(step) for step in plan]


def test_elimination_removes_a_detour_and_keeps_a_tight_plan(blocks_4_2):
    compiled = compile_task(blocks_4_2)
    shortened = eliminate_actions(compiled, ops_of(compiled, DETOUR_PLAN))
    assert [compiled.steps[o] for o in shortened] == list(PLAN_4_2)
    assert eliminate_actions(compiled, ops_of(compiled, PLAN_4_2)) == ops_of(compiled, PLAN_4_2)


def test_elimination_drops_steps_after_the_goal(blocks_4_2):
    compiled = compile_task(blocks_4_2)
    extra = ops_of(compiled, Plan.of([["unstack", "a", "b"], ["stack", "a", "b"]]))
    assert eliminate_actions(compiled, ops_of(compiled, PLAN_4_2) + extra) == ops_of(compiled, PLAN_4_2)


@pytest.mark.parametrize("seed", range(3))
def test_lookahead_follows_applicable_relaxed_plan_operators(sct, seed):
    compiled = compile_task(random_task(sct, 12, seed))
    relaxed = RelaxedExploration(compiled)
    h = relaxed.ff(compiled.init)
    members = {o for r in relaxed.relaxed_plan for o in relaxed.members[r]}
    path = relaxed_plan_lookahead(compiled, relaxed, compiled.init)
    assert 0 < len(path) <= h
    state = compiled.init
    for op, after in path:
        assert op in members and compiled.applicable(op, state)
        state = compiled.apply(op, state)
        assert state == after


@pytest.mark.parametrize("n_blocks", [30, 50])
def test_gbfs_plans_at_scale_are_valid_and_traced(sct, n_blocks):
    task = random_task(sct, n_blocks, 1)
    result = sct.solve(task, "gbfs", timeout_s=60, trace=True)
    assert result.solved and ref.simulate(task, result.plan) is not None
    assert [s.action for s in result.trace.steps] == list(result.plan)
    assert all(s.heuristic is not None for s in result.trace.steps)
    # the plan is action-eliminated: no single step can be dropped (with what then fails)
    compiled = compile_task(task)
    assert eliminate_actions(compiled, ops_of(compiled, result.plan)) == ops_of(compiled, result.plan)


def test_a_detour_the_lookahead_led_into_is_replaced_by_a_search_without_it(sct):
    """ged d-10-4: the lookahead's plan is 460 steps where hFF(init) is 53; the search without
    lookahead (within as many stored states) finds 72 steps, Fast Downward's length, and wins."""
    from sct_search.lazy_gbfs import lazy_gbfs
    from sct_search.limits import Limits
    from sct_search.planners import DETOUR_FACTOR, LamaSearch

    from sct_sdk.grounding import SuccessorGenerator

    task = sct.load_task(CORPUS / "ged-sat14-strips/domain.pddl", CORPUS / "ged-sat14-strips/d-10-4.pddl")
    compiled = compile_task(task)
    search = LamaSearch(compiled, SuccessorGenerator(compiled), {})
    alone = lazy_gbfs(compiled, search.successors, search.relaxed, Limits(60, None, len(compiled.atoms)), None,
                      search.landmarks, lookahead=True)
    detour = search.plan(alone)
    assert len(detour) > DETOUR_FACTOR * alone.space.h[0]
    result = sct.solve(task, "gbfs", timeout_s=60)
    assert result.solved and ref.simulate(task, result.plan) is not None
    assert len(result.plan) == 72 < len(detour)
    assert result.expanded > alone.expanded  # both searches are counted
    # a plan within the factor gets no second search: 50 blocks keeps its lookahead plan
    blocks = random_task(sct, 50, 1)
    assert sct.solve(blocks, "gbfs", timeout_s=60).expanded == 1033

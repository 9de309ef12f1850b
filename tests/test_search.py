"""The gbfs and astar planners: valid, optimal where promised, limits, traces, n_plans."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from sct_suites import random_blocks

from sct_sdk import Sct
from sct_sdk.grounding import compile_task
from sct_sdk.model import Plan, Step, Task
from sct_sdk.planners import SolveOptions, SolveStatus

from . import lifted_reference as ref
from .conftest import IPC_CORPUS as CORPUS
from .test_grounding import NEG_EQ_DOMAIN, NEG_EQ_PROBLEM, road_task

REFERENCE = {e["problem"]: e for e in json.loads((CORPUS / "reference.json").read_text())}

TRAP_DOMAIN = """(define (domain trap)
  (:requirements :strips :typing)
  (:types place)
  (:predicates (at ?p - place) (road ?a - place ?b - place) (alive))
  (:action move :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (road ?a ?b) (alive))
    :effect (and (at ?b) (not (at ?a))))
  (:action leap :parameters (?a - place ?b - place)
    :precondition (and (at ?a) (alive))
    :effect (and (at ?b) (not (at ?a)) (not (alive)))))
"""
TRAP_PROBLEM = """(define (problem trap-1) (:domain trap)
  (:objects p1 p2 p3 p4 - place)
  (:init (at p1) (alive) (road p1 p2) (road p2 p3) (road p3 p4))
  (:goal (and (at p4) (alive))))
"""


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


def parse(sct: Sct, domain_text: str, problem_text: str) -> Task:
    domain = sct.parse_domain(domain_text)
    return Task(domain, sct.parse_problem(problem_text, domain))


def load(sct: Sct, problem: str) -> Task:
    domain = REFERENCE[problem]["domain"]
    return sct.load_task(CORPUS / domain, CORPUS / problem)


def assert_valid(task: Task, plan: Plan, cost: float | None = None) -> None:
    """The plan is valid on the compiled task and, independently, on the lifted model."""
    compiled = compile_task(task)
    simulated = compiled.simulate(plan)
    assert simulated is not None and compiled.is_goal(simulated[0][-1])
    checked = ref.simulate(task, plan)
    assert checked is not None, f"invalid plan {[str(s) for s in plan]}"
    if cost is not None:
        assert cost == pytest.approx(checked[1]) == pytest.approx(simulated[1])


def test_plugin_registers_both_planners(sct):
    assert {"gbfs", "astar"} <= set(sct.planners.names())
    assert sct.planners.get("astar").supports_optimal and sct.planners.get("gbfs").supports_optimal


OPTIMAL = ["blocks/probBLOCKS-4-1.pddl", "blocks/probBLOCKS-4-2.pddl", "blocks/probBLOCKS-5-2.pddl",
           "gripper/prob01.pddl"]


@pytest.mark.parametrize("problem", OPTIMAL)
def test_astar_lengths_are_optimal(sct, problem):
    task = load(sct, problem)
    result = sct.solve(task, "astar")
    assert result.status is SolveStatus.SOLVED
    assert_valid(task, result.plan, result.cost)
    assert len(result.plan) == ref.optimal_length(task)
    assert len(result.plan) <= REFERENCE[problem]["length"]
    assert sct.solve(task, "gbfs", optimal=True).plan == result.plan


def test_known_optimal_lengths(sct):
    # published optimal lengths of these IPC problems
    expected = {"blocks/probBLOCKS-4-1.pddl": 10, "blocks/probBLOCKS-4-2.pddl": 6,
                "blocks/probBLOCKS-5-2.pddl": 16, "gripper/prob01.pddl": 11}
    assert {p: len(sct.solve(load(sct, p), "astar").plan) for p in expected} == expected


@pytest.mark.parametrize("n,seed", [(6, s) for s in range(4)])
def test_astar_matches_reference_bfs_on_random_blocks(sct, n, seed):
    task = parse(sct, random_blocks.DOMAIN, random_blocks.problem_text(n, seed))
    result = sct.solve(task, "astar")
    assert_valid(task, result.plan, result.cost)
    assert len(result.plan) == ref.optimal_length(task)


PARSEABLE = ["airport/p01-airport1-p1.pddl", "blocks/probBLOCKS-5-2.pddl", "depot/p01.pddl",
             "driverlog/p01.pddl", "gripper/prob02.pddl", "logistics00/probLOGISTICS-4-0.pddl",
             "miconic/s1-0.pddl", "rovers/p01.pddl", "satellite/p01-pfile1.pddl", "zenotravel/p01.pddl"]


@pytest.mark.parametrize("problem", PARSEABLE)
def test_gbfs_plans_are_valid(sct, problem):
    task = load(sct, problem)
    result = sct.solve(task, "gbfs", timeout_s=20)
    assert result.status is SolveStatus.SOLVED
    assert_valid(task, result.plan, result.cost)
    assert result.cost == len(result.plan)
    assert result.expanded > 0 and result.generated >= result.expanded
    assert result.stats["operators"] == compile_task(task).n_operators
    assert result.stats["evaluations"] >= result.expanded and result.stats["grounding_s"] > 0


@pytest.mark.parametrize("n", [8, 12, 20])
def test_gbfs_solves_random_blocks(sct, n):
    task = parse(sct, random_blocks.DOMAIN, random_blocks.problem_text(n, 7))
    result = sct.solve(task, "gbfs", timeout_s=20)
    assert_valid(task, result.plan, result.cost)


def test_negative_preconditions_and_equality_in_search(sct):
    task = parse(sct, NEG_EQ_DOMAIN, NEG_EQ_PROBLEM)
    for planner in ("gbfs", "astar"):
        result = sct.solve(task, planner)
        assert_valid(task, result.plan)
    # optimal: switch l1 on, bridge to l3, switch l1 off (bridge l3 l3 is excluded by the inequality)
    assert [str(s) for s in sct.solve(task, "astar").plan] == ["(switch-on l1 kitchen)", "(bridge l1 l3)",
                                                              "(switch-off l1)"]


def test_astar_uses_action_costs():
    task = road_task(cost_of_direct=10.0)
    result = Sct().solve(task, "astar")
    assert [str(s) for s in result.plan] == ["(drive x y)", "(drive y z)"] and result.cost == 4.0
    cheap = Sct().solve(road_task(cost_of_direct=3.0), "astar")
    assert [str(s) for s in cheap.plan] == ["(drive x z)"] and cheap.cost == 3.0
    satisficing = Sct().solve(task, "gbfs")  # hFF guides by length; the cost is still reported
    assert [str(s) for s in satisficing.plan] == ["(drive x z)"] and satisficing.cost == 10.0


def test_unsolvable_relaxed_goal(sct):
    task = parse(sct, NEG_EQ_DOMAIN, NEG_EQ_PROBLEM.replace("(on l3)", "(on l4)"))
    for planner in ("gbfs", "astar"):
        result = sct.solve(task, planner)
        assert result.status is SolveStatus.UNSOLVABLE and result.plan is None


def test_unsolvable_by_exhausting_the_state_space(sct):
    # both at p1 and at p4: relaxed-reachable, but the agent is in one place only
    task = parse(sct, TRAP_DOMAIN, TRAP_PROBLEM.replace("(at p4) (alive)", "(at p4) (at p1)"))
    assert compile_task(task).goal_reachable
    for planner in ("gbfs", "astar"):
        result = sct.solve(task, planner)
        assert result.status is SolveStatus.UNSOLVABLE and result.expanded > 0


def test_timeout_is_honoured(sct):
    task = parse(sct, random_blocks.DOMAIN, random_blocks.problem_text(14, 2))
    result = sct.solve(task, "astar", timeout_s=0.3)
    assert result.status is SolveStatus.TIMEOUT and result.plan is None
    assert result.time_s < 1.0 and result.expanded > 0


def test_memory_limit_is_honoured(sct):
    task = parse(sct, random_blocks.DOMAIN, random_blocks.problem_text(40, 2))
    assert sct.solve(task, "gbfs", timeout_s=60).solved  # solvable, given the memory
    result = sct.solve(task, "gbfs", memory_limit_mb=1, timeout_s=30)
    assert result.status is SolveStatus.MEMORY and result.plan is None
    assert result.message.startswith(f"memory limit of 1 MB during {result.phase} (")
    assert result.phase in ("grounding", "search")  # the run's memory, or the search's stored nodes
    assert result.phase == "grounding" or result.expanded > 0


def test_deterministic_across_runs_and_hash_seeds(sct):
    problem = CORPUS / "logistics00/probLOGISTICS-4-0.pddl"
    task = load(sct, "logistics00/probLOGISTICS-4-0.pddl")
    plans = {tuple(map(str, sct.solve(task, "gbfs").plan)) for _ in range(2)}
    assert len(plans) == 1
    code = ("from sct_sdk import Sct; s=Sct(); t=s.load_task(%r,%r); "
            "print('|'.join(map(str, s.solve(t,'gbfs').plan)))" % (str(CORPUS / "logistics00/domain.pddl"),
                                                                     str(problem)))
    for hash_seed in ("1", "2"):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                             env={**os.environ, "PYTHONHASHSEED": hash_seed}).stdout.strip()
        assert tuple(out.split("|")) in plans


def check_trace(task: Task, result) -> None:
    trace = result.trace
    assert [t.action for t in trace.steps] == list(result.plan)
    state = task.problem.init
    for t in trace.steps:
        assert t.state == state
        applicable = ref.applicable_steps(task, state)
        assert t.action not in t.alternatives
        assert set(t.alternatives) | {t.action} == applicable and len(t.alternatives) == len(applicable) - 1
        assert t.heuristic is not None
        state = ref.apply_step(task, state, t.action)[0]
    assert trace.final_state == state and ref.is_goal(task, state)


@pytest.mark.parametrize("planner", ["gbfs", "astar"])
def test_trace_chains_states_and_lists_real_alternatives(sct, planner):
    task = load(sct, "gripper/prob01.pddl")
    result = sct.solve(task, planner, trace=True)
    check_trace(task, result)
    h0 = result.trace.steps[0].heuristic
    compiled = compile_task(task)
    from sct_search.heuristics import RelaxedExploration
    from sct_search.lmcut import LmCut
    exploration = RelaxedExploration(compiled)
    assert h0 == (LmCut(compiled, exploration)(compiled.init) if planner == "astar" else exploration.ff(compiled.init))
    assert sct.solve(task, planner).trace is None


@pytest.mark.parametrize("planner", ["gbfs", "astar"])
def test_trace_records_dead_ends_where_the_search_met_them(sct, planner):
    task = parse(sct, TRAP_DOMAIN, TRAP_PROBLEM)
    result = sct.solve(task, planner, trace=True)
    check_trace(task, result)
    assert [str(s) for s in result.plan] == ["(move p1 p2)", "(move p2 p3)", "(move p3 p4)"]
    dead = result.trace.dead_ends
    assert dead, "the relaxed plan (leap p1 p4) misleads the search into a dead end"
    for d in dead:
        plan_state = result.trace.steps[d.at_step].state
        assert d.action in ref.applicable_steps(task, plan_state) and d.action != result.plan[d.at_step]
        assert d.action.name == "leap" and not ref.applicable_steps(task, d.state)
        assert d.reason == "relaxed goal unreachable"
    if planner == "gbfs":  # hFF's helpful action at the start is (leap p1 p4): tried first
        assert dead[0].at_step == 0 and str(dead[0].action) == "(leap p1 p4)"


@pytest.mark.parametrize("planner", ["gbfs", "astar"])
def test_n_plans_are_distinct_and_valid(sct, planner):
    task = load(sct, "gripper/prob01.pddl")
    result = sct.solve(task, planner, n_plans=3, seed=5)
    assert len(result.plans) == 3 and len({p.steps for p in result.plans}) == 3
    assert result.plans[0] == result.plan
    for plan in result.plans:
        assert_valid(task, plan)
        if planner == "astar":
            assert len(plan) == 11
    again = sct.solve(task, planner, n_plans=3, seed=5)
    assert again.plans == result.plans
    assert sct.solve(task, planner, n_plans=3, seed=6).plan == result.plan  # seed only shuffles the extras


def test_solve_options_reach_the_planner_directly():
    from sct_search.planners import GbfsPlanner
    task = road_task()
    result = GbfsPlanner().solve(task, SolveOptions(optimal=True))
    assert result.cost == 4.0 and result.planner == "gbfs"
    assert result.plan == Plan((Step("drive", ("x", "y")), Step("drive", ("y", "z"))))


@pytest.mark.parametrize("problem", ["blocks/probBLOCKS-5-2.pddl", "gripper/prob01.pddl",
                                     "airport/p01-airport1-p1.pddl", "miconic/s1-0.pddl"])
def test_landmarks_hold_on_every_plan(sct, problem):
    from sct_search.heuristics import RelaxedExploration
    from sct_search.landmarks import LandmarkCount, find_landmarks
    task = load(sct, problem)
    compiled = compile_task(task)
    landmarks = find_landmarks(compiled, RelaxedExploration(compiled))
    assert landmarks.count > compiled.goal_pos.bit_count()  # more than the goals themselves
    plans = sct.solve(task, "astar", n_plans=3).plans + sct.solve(task, "gbfs", n_plans=3).plans
    for plan in plans:
        states = compiled.simulate(plan)[0]
        seen = 0
        for state in states:
            seen |= state
        assert seen & landmarks.atoms == landmarks.atoms, f"a landmark is never true on {plan}"
    hlm = LandmarkCount(landmarks)
    assert hlm.value(hlm.accept(None, compiled.init), compiled.init) >= (landmarks.atoms & ~compiled.init).bit_count()


@pytest.mark.parametrize("seed", range(3))
def test_lmcut_lies_between_hmax_and_the_optimal_cost(sct, seed):
    from sct_search.heuristics import RelaxedExploration
    from sct_search.lmcut import LmCut
    task = parse(sct, random_blocks.DOMAIN, random_blocks.problem_text(6, 10 + seed))
    compiled = compile_task(task)
    relaxed = RelaxedExploration(compiled)
    lmcut = LmCut(compiled, relaxed)
    plan = sct.solve(task, "astar").plan
    for distance_to_go, state in enumerate(reversed(compiled.simulate(plan)[0])):
        assert relaxed.hmax(state) <= lmcut(state) <= distance_to_go
    assert lmcut(compiled.init) > relaxed.hmax(compiled.init)  # strictly tighter here


@pytest.mark.parametrize("planner", ["gbfs", "astar"])
def test_goal_true_initially_gives_the_empty_plan(sct, planner):
    task = parse(sct, TRAP_DOMAIN, TRAP_PROBLEM.replace("(at p4) (alive)", "(at p1)"))
    result = sct.solve(task, planner, trace=True, n_plans=2)
    assert result.solved and result.plan == Plan(()) and result.cost == 0.0
    assert result.trace.steps == () and result.trace.final_state == task.problem.init
    assert result.plans == (Plan(()),) and result.message == "found 1 distinct plans of 2"


def test_lazy_gbfs_without_landmarks_runs_on_hff_alone(sct):
    from sct_search.heuristics import RelaxedExploration
    from sct_search.lazy_gbfs import lazy_gbfs
    from sct_search.limits import Limits

    from sct_sdk.grounding import SuccessorGenerator
    task = load(sct, "gripper/prob02.pddl")
    compiled = compile_task(task)
    outcome = lazy_gbfs(compiled, SuccessorGenerator(compiled), RelaxedExploration(compiled), Limits(20, None, 0))
    ops = outcome.space.operators(outcome.space.path(outcome.goal))
    assert_valid(task, Plan(tuple(compiled.steps[o] for o in ops)))

"""Random-walk problem sampling for any domain: valid problems, certified lengths, clear errors."""

from __future__ import annotations

import random

import pytest
from sct_data import RandomWalkFamily

from sct_sdk.errors import SctError
from sct_sdk.model import Task
from sct_sdk.planners import SolveOptions
from tests.conftest import IPC_CORPUS


def corpus_task(sct, domain: str, problem: str) -> Task:
    return sct.load_task(IPC_CORPUS / domain / "domain.pddl", IPC_CORPUS / domain / problem)


def test_sampler_is_registered_and_meets_the_bucket(sct):
    seed = corpus_task(sct, "gripper", "prob01.pddl")
    sampler = sct.problem_samplers.get("random-walk")
    problems = list(sampler.sample(seed.domain, 6, seed=3, problems=[seed.problem], bucket="0-10"))
    assert len(problems) == 6
    for problem in problems:
        task = Task(seed.domain, problem)
        assert problem.objects == seed.problem.objects
        assert {a for a in seed.problem.init if a.predicate in ("room", "ball", "gripper")} <= problem.init
        assert not all(a in problem.init for a in problem.goal.positive)  # the goal does not hold initially
        result = sct.solve(task, planner="astar", optimal=True)
        assert 1 <= len(result.plan) <= 9


def test_certified_lengths_equal_fast_downwards_optimum(sct):
    seed = corpus_task(sct, "blocks", "probBLOCKS-4-1.pddl")
    family = RandomWalkFamily(seed.domain, (seed.problem,), max_length=12, sct=sct)
    rng = random.Random(7)
    fd = sct.planners.get("fast-downward")
    lengths = []
    for target in (2, 6, 10):
        drawn = family.draw(rng, target)
        task = Task(seed.domain, drawn.problem)
        assert sct.validate(task, drawn.plan).success
        reference = fd.solve(task, SolveOptions(optimal=True))
        assert len(reference.plan) == drawn.length
        lengths.append(drawn.length)
    assert lengths[0] < lengths[-1]


def test_complete_goals_fix_every_fluent(sct):
    seed = corpus_task(sct, "blocks", "probBLOCKS-4-1.pddl")
    family = RandomWalkFamily(seed.domain, (seed.problem,), goal="complete", sct=sct)
    drawn = family.draw(random.Random(1), 6)
    end = sct.validate(Task(seed.domain, drawn.problem), drawn.plan).final_state
    fluents = {a for a in end if a.predicate in ("on", "ontable", "clear", "handempty", "holding")}
    assert set(drawn.problem.goal.positive) == fluents


def test_a_domain_where_nothing_applies_is_refused(sct):
    domain = sct.parse_domain("(define (domain stuck) (:predicates (p) (q)) "
                              "(:action go :parameters () :precondition (q) :effect (p)))")
    problem = sct.parse_problem("(define (problem s) (:domain stuck) (:init (p)) (:goal (p)))", domain)
    with pytest.raises(SctError, match="no action is applicable in the initial state of problem 's'"):
        RandomWalkFamily(domain, (problem,), sct=sct).check()
    with pytest.raises(SctError, match="at least one seed problem"):
        RandomWalkFamily(domain, (), sct=sct)

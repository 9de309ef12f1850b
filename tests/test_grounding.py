"""Grounding and compilation: the compiled task must agree with the lifted model."""

from __future__ import annotations

import itertools
import random
import time

import pytest
from sct_suites import random_blocks

from sct_sdk import Sct
from sct_sdk.grounding import SuccessorGenerator, compile_task
from sct_sdk.model import (
    ActionSchema,
    Atom,
    Condition,
    Domain,
    Parameter,
    Problem,
    Step,
    Task,
)

from . import lifted_reference as ref
from .conftest import IPC_CORPUS as CORPUS

NEG_EQ_DOMAIN = """(define (domain lamps)
  (:requirements :strips :typing :negative-preconditions :equality)
  (:types lamp room)
  (:constants hall - room)
  (:predicates (on ?l - lamp) (in ?l - lamp ?r - room) (wired ?a - lamp ?b - lamp) (broken ?l - lamp))
  (:action switch-on :parameters (?l - lamp ?r - room)
    :precondition (and (in ?l ?r) (not (on ?l)) (not (broken ?l)))
    :effect (on ?l))
  (:action switch-off :parameters (?l - lamp)
    :precondition (on ?l)
    :effect (not (on ?l)))
  (:action bridge :parameters (?a - lamp ?b - lamp)
    :precondition (and (on ?a) (wired ?a ?b) (not (= ?a ?b)))
    :effect (on ?b))
  (:action light-hall :parameters (?l - lamp)
    :precondition (and (on ?l) (in ?l hall))
    :effect (not (on ?l))))
"""
NEG_EQ_PROBLEM = """(define (problem lamps-1) (:domain lamps)
  (:objects l1 l2 l3 l4 - lamp kitchen - room)
  (:init (in l1 kitchen) (in l2 hall) (wired l1 l3) (wired l3 l3) (broken l4) (in l4 kitchen))
  (:goal (and (on l3) (not (on l1)))))
"""


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


def load(sct: Sct, domain: str, problem: str) -> Task:
    return sct.load_task(CORPUS / domain, CORPUS / problem)


def parse(sct: Sct, domain_text: str, problem_text: str) -> Task:
    domain = sct.parse_domain(domain_text)
    return Task(domain, sct.parse_problem(problem_text, domain))


def naive_reachable_steps(task: Task) -> set[Step]:
    """Relaxed reachability by brute force: every typed binding, to a fixpoint."""
    reached = set(task.problem.init)
    fluents = {a.predicate for s in task.domain.actions.values() for a in (*s.add, *s.delete)}
    static_false = lambda atom: atom.predicate not in fluents and atom in task.problem.init  # noqa: E731
    steps: set[Step] = set()
    changed = True
    while changed:
        changed = False
        for schema in task.domain.actions.values():
            names = [p.name for p in schema.parameters]
            domains = [[o for o, t in task.objects.items() if task.domain.is_subtype(t, p.type)]
                       for p in schema.parameters]
            for values in itertools.product(*domains):
                b = dict(zip(names, values))
                pre = schema.precondition
                if not all(a.substitute(b) in reached for a in pre.positive):
                    continue
                if any(static_false(a.substitute(b)) for a in pre.negative):
                    continue
                if not all(b.get(x, x) == b.get(y, y) for x, y in pre.equal):
                    continue
                if any(b.get(x, x) == b.get(y, y) for x, y in pre.not_equal):
                    continue
                step = Step(schema.name, tuple(values))
                if step not in steps:
                    steps.add(step)
                    changed = True
                    reached |= {a.substitute(b) for a in schema.add}
    return steps


SMALL = [
    ("blocks/domain.pddl", "blocks/probBLOCKS-4-1.pddl"),
    ("gripper/domain.pddl", "gripper/prob01.pddl"),
    ("logistics00/domain.pddl", "logistics00/probLOGISTICS-4-0.pddl"),
    ("depot/domain.pddl", "depot/p01.pddl"),
    ("satellite/domain.pddl", "satellite/p01-pfile1.pddl"),
    ("movie/domain.pddl", "movie/prob01.pddl"),
]


@pytest.mark.parametrize("domain,problem", SMALL, ids=[p for _, p in SMALL])
def test_operators_are_exactly_the_relaxed_reachable_actions(sct, domain, problem):
    task = load(sct, domain, problem)
    compiled = compile_task(task)
    expected = naive_reachable_steps(task)
    # a reachable action requiring an atom both true and false is dropped: none here
    assert set(compiled.steps) == expected
    assert len(compiled.steps) == len(expected)
    assert list(compiled.steps) == sorted(compiled.steps, key=lambda s: (s.name, s.args))


def test_blocks_counts_and_masks(sct):
    task = load(sct, "blocks/domain.pddl", "blocks/probBLOCKS-4-1.pddl")
    c = compile_task(task)
    # 4 pick-up, 4 put-down, 16 stack, 16 unstack (stack ?x ?x is relaxed-reachable: no inequality)
    assert c.n_operators == 40
    assert len(c.atoms) == 1 + 4 * 3 + 16  # handempty, clear/ontable/holding, on
    assert c.to_state(c.init) == task.problem.init
    assert c.fluents(c.goal_pos) == frozenset(task.problem.goal.positive)
    op = c.operator(Step("unstack", ("b", "c")))
    assert c.applicable(op, c.init)
    after = c.to_state(c.apply(op, c.init))
    assert after == ref.apply_step(task, task.problem.init, Step("unstack", ("b", "c")))[0]
    assert c.from_atoms(after) == c.apply(op, c.init)


def test_negative_preconditions_equality_constants_and_static_folding(sct):
    task = parse(sct, NEG_EQ_DOMAIN, NEG_EQ_PROBLEM)
    c = compile_task(task)
    names = {str(s) for s in c.steps}
    # l4 is broken (static): switch-on l4 is folded away; l2/l3 have no room for switch-on
    assert {n for n in names if n.startswith("(switch-on")} == {"(switch-on l1 kitchen)", "(switch-on l2 hall)"}
    # bridge needs ?a != ?b: (bridge l3 l3) is excluded even though (wired l3 l3) holds
    assert {n for n in names if n.startswith("(bridge")} == {"(bridge l1 l3)"}
    # the constant hall in a precondition: only l2 is in the hall
    assert {n for n in names if n.startswith("(light-hall")} == {"(light-hall l2)"}
    # static predicates are not bits; their atoms are kept as static_atoms
    assert {a.predicate for a in c.atoms} == {"on"}
    assert Atom("wired", ("l1", "l3")) in c.static_atoms
    switch_on = c.operator(Step("switch-on", ("l1", "kitchen")))
    assert c.neg[switch_on] == 1 << c.atom_index(Atom("on", ("l1",)))
    assert c.goal_neg == 1 << c.atom_index(Atom("on", ("l1",)))
    assert c.goal_reachable


def test_unreachable_goal_detected_at_grounding(sct):
    problem = NEG_EQ_PROBLEM.replace("(on l3)", "(on l4)")  # l4 is broken: never on
    assert not compile_task(parse(sct, NEG_EQ_DOMAIN, problem)).goal_reachable
    static_goal = NEG_EQ_PROBLEM.replace("(on l3)", "(wired l3 l1)")
    assert not compile_task(parse(sct, NEG_EQ_DOMAIN, static_goal)).goal_reachable


def road_task(cost_of_direct: float = 10.0) -> Task:
    """Built on the data model directly: action costs as a function term."""
    move = ActionSchema(
        "drive", (Parameter("?a", "place"), Parameter("?b", "place")),
        Condition(positive=(Atom("at", ("?a",)), Atom("road", ("?a", "?b")))),
        add=(Atom("at", ("?b",)),), delete=(Atom("at", ("?a",)),), cost=Atom("length", ("?a", "?b")))
    domain = Domain("roads", types={"object": None, "place": "object"},
                    predicates={}, actions={"drive": move})
    roads = {("x", "z"): cost_of_direct, ("x", "y"): 2.0, ("y", "z"): 2.0}
    problem = Problem(
        "trip", "roads", objects={"x": "place", "y": "place", "z": "place"},
        init=frozenset({Atom("at", ("x",))} | {Atom("road", r) for r in roads}),
        goal=Condition(positive=(Atom("at", ("z",)),)),
        function_values={Atom("length", r): v for r, v in roads.items()})
    return Task(domain, problem)


def test_action_costs_from_function_values():
    c = compile_task(road_task())
    costs = {str(s): c.cost[o] for o, s in enumerate(c.steps)}
    assert costs == {"(drive x y)": 2.0, "(drive x z)": 10.0, "(drive y z)": 2.0}
    assert not c.unit_cost


def test_successor_generator_matches_brute_force_and_model(sct):
    task = parse(sct, random_blocks.DOMAIN, random_blocks.problem_text(7, 3))
    c = compile_task(task)
    gen = SuccessorGenerator(c)
    rng = random.Random(0)
    state = c.init
    for _ in range(60):
        ops = gen.applicable(state)
        assert ops == [o for o in range(c.n_operators) if c.applicable(o, state)]
        assert {c.steps[o] for o in ops} == ref.applicable_steps(task, c.to_state(state))
        state = c.apply(rng.choice(ops), state)


def test_successor_generator_with_negative_preconditions(sct):
    task = parse(sct, NEG_EQ_DOMAIN, NEG_EQ_PROBLEM)
    c = compile_task(task)
    gen = SuccessorGenerator(c)
    for bits in range(1 << len(c.atoms)):
        assert {c.steps[o] for o in gen.applicable(bits)} == ref.applicable_steps(task, c.to_state(bits))


def test_grounding_20_blocks_is_fast(sct):
    task = parse(sct, random_blocks.DOMAIN, random_blocks.problem_text(20, 1))
    best = min(_timed(compile_task, task) for _ in range(3))
    assert compile_task(task).n_operators == 840
    assert best < 0.1  # ~19 ms measured on the 2-core dev machine; generous for shared CI


def _timed(fn, *args) -> float:
    started = time.perf_counter()
    fn(*args)
    return time.perf_counter() - started

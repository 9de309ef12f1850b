"""The planners on ADL tasks: conditional effects, derived predicates (recursive, negated,
stratified), quantified and disjunctive conditions.

Tasks are built from the model classes (not parsed).  Every plan is simulated on the
compiled task; A* (LM-cut over the admissible ADL relaxation) must find plans as short as
breadth-first search; hFF is 0 exactly in goal states and finite where the goal is
reachable; LM-cut never overestimates; the C extension gives the Python fallback's results.
Problems of the ADL corpus (``shared/corpus/ipc-adl``) are solved too.
"""

from __future__ import annotations

import json
import random
from collections import deque
from pathlib import Path

import pytest
from sct_search.elimination import eliminate_actions
from sct_search.heuristics import INFINITY, RelaxedExploration
from sct_search.landmarks import LandmarkCount, find_landmarks
from sct_search.lmcut import LmCut
from sct_search.lookahead import relaxed_plan_lookahead

from sct_sdk import Sct
from sct_sdk.grounding import CompiledTask, SuccessorGenerator, compile_task
from sct_sdk.model import (
    ActionSchema,
    And,
    Axiom,
    Condition,
    ConditionalEffect,
    Domain,
    Exists,
    Forall,
    Imply,
    Not,
    Or,
    PredicateDef,
    Problem,
    Task,
)

from .adl_tasks import HOME_GOAL, A, P, briefcase_task
from .test_relaxed_native import assert_same_ff, assert_same_search, both, needs_native


def preds(**arities: tuple[tuple[str, str], ...]) -> dict[str, PredicateDef]:
    return {name: PredicateDef(name, tuple(P(v, t) for v, t in params)) for name, params in arities.items()}


# --- tasks ---------------------------------------------------------------------------------------
def briefcase(n_objects: int = 2) -> Task:
    """The shared briefcase (``move`` carries what is in it), object ``b<i>`` starting at
    ``l<i>``; the goal: every object at home and out of the briefcase (a forall goal)."""
    return briefcase_task(HOME_GOAL, {f"b{i}": f"l{i}" for i in range(n_objects)})


def _bridge_domain() -> Domain:
    """Walk anywhere ``connected`` (derived: the transitive closure of ``edge``); carry a plank
    to build a new edge; burn an edge."""
    return Domain(
        "bridges", (":adl", ":derived-predicates"), {"object": None, "node": "object"}, {},
        preds(edge=(("?x", "node"), ("?y", "node")), connected=(("?x", "node"), ("?y", "node")),
              at=(("?x", "node"),), plank=(("?x", "node"),), carrying=()),
        {}, {
            "go": ActionSchema("go", (P("?x", "node"), P("?y", "node")),
                               Condition((A("at", "?x"), A("connected", "?x", "?y"))),
                               (A("at", "?y"),), (A("at", "?x"),)),
            "pick": ActionSchema("pick", (P("?x", "node"),),
                                 Condition((A("at", "?x"), A("plank", "?x")), (A("carrying"),)),
                                 (A("carrying"),), (A("plank", "?x"),)),
            "bridge": ActionSchema("bridge", (P("?x", "node"), P("?y", "node")),
                                   Condition((A("at", "?x"), A("carrying")), not_equal=(("?x", "?y"),)),
                                   (A("edge", "?x", "?y"),), (A("carrying"),)),
            "burn": ActionSchema("burn", (P("?x", "node"), P("?y", "node")),
                                 Condition((A("at", "?x"), A("edge", "?x", "?y"))), (), (A("edge", "?x", "?y"),)),
        },
        axioms=(
            Axiom(A("connected", "?x", "?y"), (P("?x", "node"), P("?y", "node")),
                  Condition((A("edge", "?x", "?y"),))),
            Axiom(A("connected", "?x", "?z"), (P("?x", "node"), P("?z", "node")),
                  Condition(formulas=(Exists((P("?y", "node"),),
                                             And((A("edge", "?x", "?y"), A("connected", "?y", "?z")))),))),
        ))


def bridges(negated_goal: bool = False) -> Task:
    """Recursive derived ``connected`` in a precondition: walk n0 -> n2 over a chain, fetch the
    plank, bridge to n3.  With ``negated_goal`` the goal also wants ``(not (connected n2 n0))``
    (the negation of a recursive derived atom), so an edge back has to burn."""
    nodes = {f"n{i}": "node" for i in range(5)}
    init = {A("at", "n0"), A("edge", "n0", "n1"), A("edge", "n1", "n2"), A("edge", "n2", "n4"), A("plank", "n2")}
    goal = Condition((A("at", "n3"),))
    if negated_goal:
        init |= {A("edge", "n4", "n0")}
        goal = Condition((A("at", "n3"),), (A("connected", "n2", "n0"),))
    return Task(_bridge_domain(), Problem("p", "bridges", nodes, frozenset(init), goal))


def guards() -> Task:
    """A negated derived precondition, two strata: entering a room needs it not ``alarmed``
    (derived: some guard in it); the goal wants every room ``calm`` (derived from the negation
    of ``alarmed``), so the guard must end in the corridor ``c``."""
    domain = Domain(
        "guards", (":adl", ":derived-predicates"), {"object": None, "room": "object", "guard": "object"}, {},
        preds(at=(("?r", "room"),), door=(("?a", "room"), ("?b", "room")), post=(("?g", "guard"), ("?r", "room")),
              alarmed=(("?r", "room"),), calm=(("?r", "room"),), corridor=(("?r", "room"),)),
        {}, {
            "enter": ActionSchema("enter", (P("?a", "room"), P("?b", "room")),
                                  Condition((A("at", "?a"), A("door", "?a", "?b")), (A("alarmed", "?b"),)),
                                  (A("at", "?b"),), (A("at", "?a"),)),
            "lure": ActionSchema("lure", (P("?g", "guard"), P("?a", "room"), P("?b", "room")),
                                 Condition((A("post", "?g", "?a"), A("door", "?a", "?b"))),
                                 (A("post", "?g", "?b"),), (A("post", "?g", "?a"),)),
        },
        axioms=(
            Axiom(A("alarmed", "?r"), (P("?r", "room"),),
                  Condition(formulas=(Exists((P("?g", "guard"),), A("post", "?g", "?r")),))),
            Axiom(A("calm", "?r"), (P("?r", "room"),),
                  Condition(formulas=(Or((Not(A("alarmed", "?r")), A("corridor", "?r"))),))),
        ))
    rooms = {r: "room" for r in ("a", "b", "c", "d")}
    doors = {("a", "b"), ("b", "c"), ("b", "d"), ("c", "b"), ("d", "b"), ("b", "a")}
    init = frozenset({A("at", "a"), A("post", "g", "b"), A("corridor", "c")} | {A("door", x, y) for x, y in doors})
    goal = Condition((A("at", "d"),), formulas=(Forall((P("?r", "room"),), A("calm", "?r")),))
    return Task(domain, Problem("p", "guards", rooms | {"g": "guard"}, init, goal))


def locked_door() -> Task:
    """A disjunctive precondition (``unlock`` with the key or the crowbar) and an implication
    (entering a locked room needs the door open)."""
    domain = Domain(
        "door", (":adl",), {"object": None, "room": "object", "item": "object"}, {},
        preds(at=(("?r", "room"),), link=(("?a", "room"), ("?b", "room")), lies=(("?i", "item"), ("?r", "room")),
              holding=(("?i", "item"),), locked=(("?r", "room"),), open=()),
        {}, {
            "move": ActionSchema("move", (P("?a", "room"), P("?b", "room")),
                                 Condition((A("at", "?a"), A("link", "?a", "?b")),
                                           formulas=(Imply(A("locked", "?b"), A("open")),)),
                                 (A("at", "?b"),), (A("at", "?a"),)),
            "pickup": ActionSchema("pickup", (P("?i", "item"), P("?r", "room")),
                                   Condition((A("at", "?r"), A("lies", "?i", "?r"))),
                                   (A("holding", "?i"),), (A("lies", "?i", "?r"),)),
            "unlock": ActionSchema("unlock", (),
                                   Condition(formulas=(Or((A("holding", "key"), A("holding", "crowbar"))),)),
                                   (A("open"),)),
        })
    rooms = {f"r{i}": "room" for i in range(5)}
    links = [("r0", "r1"), ("r1", "r2"), ("r2", "r3"), ("r0", "r4")]
    init = frozenset({A("at", "r0"), A("locked", "r3"), A("lies", "key", "r2"), A("lies", "crowbar", "r4")}
                     | {A("link", a, b) for a, b in links} | {A("link", b, a) for a, b in links})
    objects = rooms | {"key": "item", "crowbar": "item"}
    return Task(domain, Problem("p", "door", objects, init, Condition((A("at", "r3"),))))


def carousel() -> Task:
    """One operator whose conditional effects move every token a cell on (a rotation, as in
    rubiks-cube): two spins, and a swap that exchanges the tokens of c0 and c1."""
    tok, cell = P("?t", "tok"), P("?x", "cell")
    domain = Domain(
        "carousel", (":adl",), {"object": None, "tok": "object", "cell": "object"}, {},
        preds(at=(("?t", "tok"), ("?x", "cell")), next=(("?x", "cell"), ("?y", "cell"))),
        {}, {
            "spin": ActionSchema("spin", (), conditional=(ConditionalEffect(
                (tok, cell, P("?y", "cell")), Condition((A("at", "?t", "?x"), A("next", "?x", "?y"))),
                (A("at", "?t", "?y"),), (A("at", "?t", "?x"),)),)),
            "swap": ActionSchema("swap", (), conditional=(
                ConditionalEffect((tok,), Condition((A("at", "?t", "c0"),)),
                                  (A("at", "?t", "c1"),), (A("at", "?t", "c0"),)),
                ConditionalEffect((tok,), Condition((A("at", "?t", "c1"),)),
                                  (A("at", "?t", "c0"),), (A("at", "?t", "c1"),)))),
        })
    objects = {"a": "tok", "b": "tok", "c": "tok", "c0": "cell", "c1": "cell", "c2": "cell"}
    init = frozenset({A("at", "a", "c0"), A("at", "b", "c1"), A("at", "c", "c2"),
                      A("next", "c0", "c1"), A("next", "c1", "c2"), A("next", "c2", "c0")})
    goal = Condition((A("at", "a", "c2"), A("at", "b", "c0"), A("at", "c", "c1")))
    return Task(domain, Problem("p", "carousel", objects, init, goal))


TASKS = {
    "briefcase": (briefcase, 7),
    "briefcase3": (lambda: briefcase(3), 10),
    "bridges": (bridges, 4),
    "bridges-negated-goal": (lambda: bridges(True), 5),
    "guards": (guards, 3),
    "locked-door": (locked_door, 5),
    "carousel": (carousel, 2),
}


# --- helpers -------------------------------------------------------------------------------------
def state_space(compiled: CompiledTask) -> tuple[list[int], dict[int, int]]:
    """The reachable states (breadth-first) and each one's distance to the nearest goal."""
    successors = SuccessorGenerator(compiled)
    order, edges, seen = [compiled.init], {}, {compiled.init}
    queue = deque(order)
    while queue:
        s = queue.popleft()
        edges[s] = [compiled.apply(op, s) for op in successors.applicable(s)]
        for t in edges[s]:
            if t not in seen:
                seen.add(t)
                order.append(t)
                queue.append(t)
    back: dict[int, list[int]] = {s: [] for s in order}
    for s, ts in edges.items():
        for t in ts:
            back[t].append(s)
    goal_distance = {s: 0 for s in order if compiled.is_goal(s)}
    queue = deque(goal_distance)
    while queue:
        t = queue.popleft()
        for s in back[t]:
            if s not in goal_distance:
                goal_distance[s] = goal_distance[t] + 1
                queue.append(s)
    return order, goal_distance


def assert_valid(compiled: CompiledTask, plan) -> None:
    simulated = compiled.simulate(plan)
    assert simulated is not None, "a step of the plan does not apply"
    assert compiled.is_goal(simulated[0][-1]), "the plan does not reach the goal"


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


# --- the tasks are ADL and what they should be -----------------------------------------------
@pytest.mark.parametrize("name", TASKS)
def test_tasks_are_adl_with_the_expected_optimum(name):
    make, optimum = TASKS[name]
    compiled = compile_task(make())
    assert not compiled.is_strips
    assert state_space(compiled)[1][compiled.init] == optimum


# --- planners --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", TASKS)
@pytest.mark.parametrize("planner, options", [("gbfs", {}), ("astar", {}), ("gbfs", {"optimal": True})],
                         ids=["gbfs", "astar", "gbfs-optimal"])
def test_planners_solve_adl_tasks(sct, name, planner, options):
    make, optimum = TASKS[name]
    task = make()
    result = sct.solve(task, planner, timeout_s=60, **options)
    assert result.solved, result.message
    compiled = compile_task(task)
    assert_valid(compiled, result.plan)
    if planner == "astar" or options:
        assert len(result.plan) == optimum == result.cost
    else:
        assert len(result.plan) >= optimum


@pytest.mark.parametrize("name", ["briefcase", "bridges-negated-goal", "guards"])
def test_several_plans_and_the_trace_on_adl(sct, name):
    task = TASKS[name][0]()
    result = sct.solve(task, "gbfs", timeout_s=60, trace=True, n_plans=2)
    assert result.solved and result.trace is not None
    assert [s.action for s in result.trace.steps] == list(result.plan)
    compiled = compile_task(task)
    for plan in result.plans:
        assert_valid(compiled, plan)
    # trace states hold no derived atoms (they follow from the others)
    assert not any(a.predicate.startswith("@") or a.predicate in ("connected", "alarmed", "calm")
                   for s in result.trace.steps for a in s.state)


def test_unsolvable_adl_task_is_reported(sct):
    task = briefcase(1)
    problem = task.problem
    goal = Condition(formulas=(Forall((P("?x", "obj"),), And((A("at", "?x", "home"), A("at", "?x", "l0")))),))
    unsolvable = Task(task.domain, Problem(problem.name, problem.domain_name, problem.objects, problem.init, goal))
    for planner in ("gbfs", "astar"):
        result = sct.solve(unsolvable, planner, timeout_s=30)
        assert result.status.value in ("unsolvable",), (planner, result.status, result.message)


# --- heuristics ------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", TASKS)
def test_hff_is_zero_exactly_in_goal_states_and_lmcut_admissible(name):
    compiled = compile_task(TASKS[name][0]())
    relaxed = RelaxedExploration(compiled)
    lmcut = LmCut(compiled, RelaxedExploration(compiled))
    states, distance = state_space(compiled)
    informative = 0
    for state in states:
        h = relaxed.ff(state)
        assert (h == 0) == compiled.is_goal(state)
        if state in distance:
            assert h != INFINITY
            value = lmcut(state)
            assert value <= distance[state]
            assert relaxed.hmax(state) <= distance[state]
            informative += value > 1
        else:
            assert lmcut(state) >= 0
        assert set(relaxed.preferred) <= {o for o in range(compiled.n_operators) if compiled.applicable(o, state)}
        assert relaxed.preferred == sorted(set(relaxed.preferred))
    # (in carousel one spin pays for every later one: 1 is all LM-cut can see there)
    assert informative or name == "carousel", "LM-cut should see more than one step somewhere"


def test_hff_counts_an_operator_once_for_its_conditional_effects():
    compiled = compile_task(briefcase(2))
    relaxed = RelaxedExploration(compiled)
    # the relaxed plan: to each object, put it in, one move home for both (its two effects)
    assert relaxed.ff(compiled.init) == 5
    moves_home = {relaxed.group[r] for r in relaxed.relaxed_plan if relaxed.conditional_of[r] >= 0}
    assert len(moves_home) == 1 and str(compiled.steps[moves_home.pop()]).startswith("(move")
    assert {str(compiled.steps[o]) for o in relaxed.preferred} == {"(move home l0)", "(move home l1)"}


def test_negated_derived_atoms_get_not_facts_and_recursive_ones_are_dropped():
    compiled = compile_task(guards())
    relaxed = RelaxedExploration(compiled)
    derived = {compiled.atoms[bit.bit_length() - 1] for bit, _ in relaxed.negated
               if compiled.derived_mask & bit}
    assert A("alarmed", "b") in derived  # a precondition's, with negated axioms of its rules
    recursive = RelaxedExploration(compile_task(bridges(True)))
    assert not any(recursive.task.derived_mask & bit for bit, _ in recursive.negated)
    assert recursive.ff(recursive.task.init) not in (0, INFINITY)


def test_strips_tasks_keep_the_plain_exploration(sct):
    from sct_suites import random_blocks
    domain = sct.parse_domain(random_blocks.DOMAIN)
    compiled = compile_task(Task(domain, sct.parse_problem(random_blocks.problem_text(6, 1), domain)))
    assert compiled.is_strips and compiled.relaxed is compiled
    relaxed = RelaxedExploration(compiled)
    assert relaxed.step is relaxed.group is relaxed.conditional_of is None and relaxed.n_extra == 0


# --- landmarks, lookahead, action elimination -------------------------------------------------
def test_landmarks_over_the_relaxed_view():
    compiled = compile_task(briefcase(2))
    landmarks = find_landmarks(compiled, RelaxedExploration(compiled))
    names = {compiled.atoms[i] for i in range(len(compiled.atoms)) if landmarks.atoms >> i & 1}
    # each object must be in the briefcase and at home at some point
    assert {A("in", "b0"), A("in", "b1"), A("at", "b0", "home"), A("at", "b1", "home")} <= names
    hlm = LandmarkCount(landmarks)
    accepted = hlm.accept(None, compiled.init)
    assert hlm.value(accepted, compiled.init) > 0
    # preferred: the applicable operators whose effects in the state achieve an open landmark
    successors = SuccessorGenerator(compiled)
    state = compiled.init
    for step in ("(move home l0)", "(put-in b0 l0)"):
        op = next(o for o in successors.applicable(state) if str(compiled.steps[o]) == step)
        state = compiled.apply(op, state)
        accepted = hlm.accept(accepted, state)
    ops = successors.applicable(state)
    preferred = {str(compiled.steps[o]) for o in hlm.preferred(accepted, compiled, ops, state)}
    assert "(move l0 home)" in preferred  # moves b0 home: by its conditional effect only
    assert "(take-out b0)" not in preferred


@pytest.mark.parametrize("name", ["briefcase3", "bridges", "locked-door", "carousel"])
def test_lookahead_applies_real_operators(name):
    compiled = compile_task(TASKS[name][0]())
    relaxed = RelaxedExploration(compiled)
    h = relaxed.ff(compiled.init)
    path = relaxed_plan_lookahead(compiled, relaxed, compiled.init)
    # each real operator once (not once per conditional effect in the relaxed plan)
    assert 0 < len(path) <= h and len({op for op, _ in path}) == len(path)
    state = compiled.init
    for op, after in path:
        assert 0 <= op < compiled.n_operators and compiled.applicable(op, state)
        state = compiled.apply(op, state)
        assert state == after


def test_action_elimination_simulates_conditional_effects():
    compiled = compile_task(briefcase(2))
    ops = {str(s): o for o, s in enumerate(compiled.steps)}
    plan = ["(move home l0)", "(put-in b0 l0)", "(move l0 l1)", "(put-in b1 l1)", "(move l1 home)",
            "(take-out b0)", "(take-out b1)"]
    detour = plan[:3] + ["(take-out b0)", "(put-in b0 l1)"] + plan[3:]  # b0 out at l1, in again
    for steps in (plan, detour, plan[:2] + ["(move l0 home)", "(move home l0)"] + plan[2:]):
        shortened = eliminate_actions(compiled, [ops[s] for s in steps])
        assert [str(compiled.steps[o]) for o in shortened] == plan
    # a step whose only use is a conditional effect stays: without it b0 stays at l0
    assert eliminate_actions(compiled, [ops[s] for s in plan]) == [ops[s] for s in plan]


# --- the C extension ---------------------------------------------------------------------------
@needs_native
@pytest.mark.parametrize("name", TASKS)
def test_native_matches_python_on_adl_tasks(monkeypatch, name):
    compiled = compile_task(TASKS[name][0]())
    native, python = both(compiled, monkeypatch)
    rng = random.Random(name)
    states = state_space(compiled)[0]
    states += [compiled.derive(rng.getrandbits(len(compiled.atoms))) for _ in range(30)]
    for state in states:
        assert native.ff(state) == python.ff(state)
        assert native.preferred == python.preferred and native.relaxed_plan == python.relaxed_plan
    assert find_landmarks(compiled, native) == find_landmarks(compiled, python)


@needs_native
@pytest.mark.parametrize("name", ["briefcase3", "guards", "bridges-negated-goal"])
def test_search_is_identical_with_and_without_the_extension_on_adl(sct, monkeypatch, name):
    assert_same_search(sct, monkeypatch, TASKS[name][0]())


# --- LM-cut explores past the goal ---------------------------------------------------------------
def test_lmcut_cuts_are_landmarks_with_costlier_zone_facts(sct):
    """STRIPS: g by A (after a, which needs p1..p4: hmax 2, 6 actions) or by B (after the chain
    c1 c2 c3 b: hmax 4, 5 actions).  Stopping hmax at the goal left B out of the first cut
    (b is costlier than g), which then was no landmark: LM-cut said 6 and A* returned 6 steps."""
    acts = {}

    def act(name, pre, add):
        acts[name] = ActionSchema(name, (), Condition(tuple(A(p) for p in pre)), tuple(A(p) for p in add))

    for i in range(1, 5):
        act(f"P{i}", [], [f"p{i}"])
    act("X", ["p1", "p2", "p3", "p4"], ["a"])
    act("A", ["a"], ["g"])
    for name, pre, add in (("C1", [], ["c1"]), ("C2", ["c1"], ["c2"]), ("C3", ["c2"], ["c3"]), ("C4", ["c3"], ["b"]),
                           ("B", ["b"], ["g"])):
        act(name, pre, add)
    names = ["p1", "p2", "p3", "p4", "a", "g", "c1", "c2", "c3", "b"]
    domain = Domain("cut", (), {"object": None}, {}, {n: PredicateDef(n, ()) for n in names}, {}, acts)
    task = Task(domain, Problem("p", "cut", {}, frozenset(), Condition((A("g"),))))
    compiled = compile_task(task)
    assert compiled.is_strips
    assert LmCut(compiled, RelaxedExploration(compiled))(compiled.init) == 5
    assert len(sct.solve(task, "astar").plan) == 5


# --- the ADL corpus ------------------------------------------------------------------------------
#: problems gbfs solves in well under a second each (of the 30, all solved within 30 s)
FAST = ["caldera-opt18-adl/p01.pddl", "citycar-opt14-adl/p2-2-2-1-2.pddl",
        "maintenance-opt14-adl/maintenance-1-3-010-010-2-000.pddl", "nurikabe-opt18-adl/p01.pddl",
        "openstacks-opt08-adl/p01.pddl", "psr-small/p03-s7-n1-l3-f70.pddl", "recharging-robots-opt23-adl/p05.pddl",
        "rubiks-cube-opt23-adl/p02.pddl", "rubiks-cube-opt23-adl/p03.pddl", "settlers-opt18-adl/p01.pddl"]
#: optimal plan lengths (unit costs), as uniform-cost search finds them
OPTIMAL = {"caldera-opt18-adl/p01.pddl": 7, "maintenance-opt14-adl/maintenance-1-3-010-010-2-002.pddl": 6,
           "nurikabe-opt18-adl/p01.pddl": 7, "psr-small/p03-s7-n1-l3-f70.pddl": 11, "rubiks-cube-opt23-adl/p03.pddl": 3}


@pytest.fixture(scope="module")
def adl_reference(adl_corpus) -> tuple[Path, dict[str, dict]]:
    """The ADL corpus and its reference entries by problem."""
    return adl_corpus, {e["problem"]: e for e in json.loads((adl_corpus / "reference.json").read_text())}


def _solve_corpus(sct, adl_reference, problem, planner, timeout_s):
    root, reference = adl_reference
    entry = reference[problem]
    task = sct.load_task(root / entry["domain"], root / entry["problem"])
    result = sct.solve(task, planner, timeout_s=timeout_s)
    assert result.solved, f"{problem}: {result.status.value} {result.message}"
    assert_valid(compile_task(task), result.plan)
    return result


@pytest.mark.parametrize("problem", FAST)
def test_gbfs_solves_adl_corpus_problems(sct, adl_reference, problem):
    _solve_corpus(sct, adl_reference, problem, "gbfs", 60)


@pytest.mark.parametrize("problem", sorted(OPTIMAL))
def test_astar_is_optimal_on_adl_corpus_problems(sct, adl_reference, problem):
    assert len(_solve_corpus(sct, adl_reference, problem, "astar", 60).plan) == OPTIMAL[problem]


@pytest.mark.slow
def test_gbfs_solves_the_whole_adl_corpus(sct, adl_reference):
    for problem in sorted(adl_reference[1]):
        _solve_corpus(sct, adl_reference, problem, "gbfs", 120)


@needs_native
@pytest.mark.parametrize("problem", ["caldera-opt18-adl/p01.pddl", "folding-opt23-adl/p01.pddl",
                                     "settlers-opt18-adl/p01.pddl", "recharging-robots-opt23-adl/p01.pddl"])
def test_native_matches_python_on_adl_corpus_problems(sct, monkeypatch, adl_reference, problem):
    root, reference = adl_reference
    entry = reference[problem]
    compiled = compile_task(sct.load_task(root / entry["domain"], root / entry["problem"]))
    native, python = both(compiled, monkeypatch)
    assert assert_same_ff(compiled, native, python, random.Random(problem)) > 0
    assert find_landmarks(compiled, native) == find_landmarks(compiled, python)

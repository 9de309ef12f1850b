"""The built-in validator: step semantics, failure diagnostics, costs, and fuzzed invariants."""

from __future__ import annotations

import gc
import itertools
from dataclasses import replace

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sct_sdk.metrics import goal_fraction, progress_score
from sct_sdk.model import ActionSchema, Atom, Condition, Domain, Parameter, Plan, PredicateDef, Problem, Step, Task
from sct_sdk.validators import FailureKind
from sct_validator import ForcedReplay, PlanValidator, SctValidator


def A(predicate: str, *args: str) -> Atom:
    return Atom(predicate, args)


def _robot_domain() -> Domain:
    robot, room, ball = Parameter("?r", "robot"), Parameter("?from", "room"), Parameter("?b", "ball")
    to, x = Parameter("?to", "room"), Parameter("?x", "room")
    here = (A("at", "?r", "?x"),)
    actions = [
        ActionSchema(
            "move",
            (robot, room, to),
            Condition(positive=(A("at", "?r", "?from"),), negative=(A("locked", "?to"),), not_equal=(("?from", "?to"),)),
            add=(A("at", "?r", "?to"), A("visited", "?to")),
            delete=(A("at", "?r", "?from"),),
        ),
        ActionSchema("stay", (robot, x), Condition(positive=here), add=here, delete=here),
        ActionSchema(
            "pick",
            (robot, ball, x),
            Condition(positive=(A("at", "?r", "?x"), A("ball-at", "?b", "?x"))),
            add=(A("carry", "?r", "?b"),),
            delete=(A("ball-at", "?b", "?x"),),
        ),
        ActionSchema("ring", (Parameter("?t", ("room", "robot")),), add=(A("visited", "hall"),)),
    ]
    return Domain(
        "robots",
        types={"object": None, "robot": "object", "room": "object", "ball": "object"},
        constants={"hall": "room"},
        predicates={p: PredicateDef(p) for p in ("at", "locked", "ball-at", "carry", "visited")},
        actions={a.name: a for a in actions},
    )


def _robot_task() -> Task:
    problem = Problem(
        "fetch",
        "robots",
        objects={"r1": "robot", "kitchen": "room", "lab": "room", "b1": "ball"},
        init=frozenset({A("at", "r1", "hall"), A("locked", "lab"), A("ball-at", "b1", "kitchen")}),
        goal=Condition(positive=(A("carry", "r1", "b1"), A("at", "r1", "hall"))),
    )
    return Task(_robot_domain(), problem)


TASK = _robot_task()
FETCH = Plan.of([("move", "r1", "hall", "kitchen"), ("pick", "r1", "b1", "kitchen"), ("move", "r1", "kitchen", "hall")])


def validate(plan, task=TASK):
    return PlanValidator(task).validate(Plan.of(plan) if not isinstance(plan, Plan) else plan)


def test_valid_plan_reaches_goal_with_state_trace():
    result = validate(FETCH)
    assert (result.valid, result.goal_reached, result.success) == (True, True, True)
    assert (result.steps, result.executed, result.first_failure, result.missing_goals) == (3, 3, None, ())
    assert (result.progress_score, result.goal_fraction, result.cost) == (1.0, 1.0, 3.0)
    assert result.states[0] == TASK.problem.init
    visited = {A("visited", "kitchen"), A("locked", "lab")}
    assert result.states[1] == {A("at", "r1", "kitchen"), A("ball-at", "b1", "kitchen"), *visited}
    assert result.final_state == {A("at", "r1", "hall"), A("visited", "hall"), A("carry", "r1", "b1"), *visited}
    assert len(result.states) == 4


def test_names_are_case_insensitive():
    plan = [("MOVE", "R1", "Hall", "KITCHEN"), ("Pick", "r1", "B1", "kitchen"), ("move", "r1", "kitchen", "HALL")]
    assert validate(plan).success


@pytest.mark.parametrize(
    ("step", "kind", "reason"),
    [
        (("mvoe", "r1", "hall", "kitchen"), FailureKind.UNKNOWN_ACTION, "unknown action 'mvoe' (did you mean 'move'?)"),
        (("fly", "r1"), FailureKind.UNKNOWN_ACTION, "unknown action 'fly'"),
        (("move", "r1", "kitchen"), FailureKind.WRONG_ARITY, "action 'move' takes 3 argument(s) (move ?r ?from ?to), got 2"),
        (("move", "r1", "hall", "garden"), FailureKind.UNKNOWN_OBJECT, "argument 3 of 'move': unknown object 'garden'"),
        (
            ("move", "b1", "hall", "kitchen"),
            FailureKind.TYPE_MISMATCH,
            "argument 1 of 'move' (?r) must be of type robot, but 'b1' is not",
        ),
        (("ring", "b1"), FailureKind.TYPE_MISMATCH, "argument 1 of 'ring' (?t) must be of type robot or room, but 'b1' is not"),
    ],
)
def test_static_failures_name_the_step_and_reason(step, kind, reason):
    result = validate([("stay", "r1", "hall"), step, ("stay", "r1", "hall")])
    failure = result.first_failure
    assert (result.valid, result.executed, result.steps) == (False, 1, 3)
    assert (failure.index, failure.kind, failure.reason, failure.unsatisfied) == (1, kind, reason, ())
    assert failure.action == Plan.of([step])[0]


def test_either_type_accepts_each_alternative():
    assert validate([("ring", "kitchen"), ("ring", "r1")]).valid


def test_precondition_failure_lists_every_unsatisfied_literal():
    result = validate([("move", "r1", "lab", "lab")])
    failure = result.first_failure
    assert failure.kind is FailureKind.PRECONDITION
    assert failure.unsatisfied == ("(at r1 lab)", "(not (locked lab))", "(not (= lab lab))")
    assert failure.reason == (
        "precondition of (move r1 lab lab) not satisfied: (at r1 lab) (not (locked lab)) (not (= lab lab))"
    )
    assert result.states == (TASK.problem.init,)


def test_add_wins_over_delete():
    result = validate([("stay", "r1", "hall")])
    assert result.valid and A("at", "r1", "hall") in result.final_state


def test_goal_reached_then_invalid_step_is_no_success():
    result = validate([*FETCH, ("pick", "r1", "b1", "hall")])
    assert (result.valid, result.goal_reached, result.success, result.executed) == (False, True, False, 3)
    assert result.first_failure.unsatisfied == ("(ball-at b1 hall)",)


def test_empty_plan_scores_the_initial_state():
    result = validate([])
    assert (result.valid, result.goal_reached, result.executed, result.states) == (True, False, 0, (TASK.problem.init,))
    assert result.missing_goals == ("(carry r1 b1)",)
    assert result.goal_fraction == 0.5
    # X' = {(at r1 hall)} (goal predicates carry, at), G = {(carry r1 b1), (at r1 hall)}
    assert result.progress_score == 0.5


def _costed_task() -> Task:
    domain = _robot_domain()
    actions = dict(domain.actions)
    actions["move"] = replace(actions["move"], cost=A("distance", "?from", "?to"))
    actions["pick"] = replace(actions["pick"], cost=2.5)
    domain = replace(domain, actions=actions, functions={"distance": PredicateDef("distance")})
    values = {A("distance", "hall", "kitchen"): 4.0, A("distance", "kitchen", "hall"): 6.0}
    return Task(domain, replace(TASK.problem, function_values=values))


def test_action_costs_from_numbers_and_function_terms():
    task = _costed_task()
    assert validate(FETCH, task).cost == 4.0 + 2.5 + 6.0
    assert validate([("stay", "r1", "hall")], task).cost == 0.0  # no cost effect in a costed domain
    unlocked = replace(task, problem=replace(task.problem, init=TASK.problem.init - {A("locked", "lab")}))
    result = validate([("move", "r1", "hall", "lab")], unlocked)
    assert result.first_failure.reason == "the cost (distance hall lab) of 'move' has no value in the problem"
    assert result.first_failure.kind is FailureKind.UNDEFINED_VALUE


def test_cost_counts_executed_steps_only():
    assert validate([("stay", "r1", "hall"), ("fly",), ("stay", "r1", "hall")]).cost == 1.0


def test_forced_replay_judges_every_step_against_the_intended_state(sct):
    plan = Plan.of([
        ("pick", "r1", "b1", "kitchen"),  # not in the kitchen: violated, carried out anyway
        ("fly",),  # no such action: outside the domain, skipped
        ("move", "r1", "hall", "kitchen"),  # applicable
        ("pick", "r1", "b1", "kitchen"),  # the forced first pick took the ball: violated
        ("move", "r1", "kitchen", "kitchen"),  # ?from = ?to: violated
        ("move", "r1", "lab"),  # wrong arity: outside
    ])
    assert validate(plan).executed == 0
    assert PlanValidator(TASK).replay(plan) == ForcedReplay(steps=6, violated=3, outside=2)
    assert sct.validators.get("sct").replay(TASK, plan) == ForcedReplay(steps=6, violated=3, outside=2)
    assert PlanValidator(TASK).replay(FETCH) == ForcedReplay(steps=3, violated=0, outside=0)


def test_registered_validator_compiles_each_task_once(sct):
    validator = sct.validators.get("sct")
    assert isinstance(validator, SctValidator)
    assert validator.for_task(TASK) is validator.for_task(TASK)
    other = _robot_task()
    assert validator.for_task(other) is not validator.for_task(TASK)
    assert sct.validate(TASK, FETCH).success


def test_compiled_validators_are_dropped_with_their_task():
    validator, task = SctValidator(), _robot_task()
    validator.validate(task, FETCH)
    assert len(validator._compiled) == 1
    del task
    gc.collect()
    assert validator._compiled == {}


def test_corpus_blocks_example_of_the_docs(sct, ipc_corpus):
    task = sct.load_task(ipc_corpus / "blocks/domain.pddl", ipc_corpus / "blocks/probBLOCKS-4-1.pddl")
    plan = Plan.of(
        [("put-down", "b"), ("unstack", "c", "a"), ("put-down", "c"), ("unstack", "a", "d"), ("stack", "a", "b")]
    )
    result = sct.validate(task, plan)
    assert (result.executed, result.first_failure.index, result.first_failure.unsatisfied) == (0, 0, ("(holding b)",))
    assert result.goal_fraction == pytest.approx(1 / 3)
    assert result.progress_score == pytest.approx(0.2)
    assert result.missing_goals == ("(on d c)", "(on a b)")


# --- fuzzing ------------------------------------------------------------------------------------

def _binding(task: Task, step) -> tuple[ActionSchema, dict[str, str]]:
    schema = task.domain.actions[step.name.lower()]
    return schema, {p.name: a.lower() for p, a in zip(schema.parameters, step.args)}


def _unsatisfied(task: Task, state, step) -> tuple[str, ...]:
    """The step's unsatisfied precondition literals, read directly off the schema."""
    schema, binding = _binding(task, step)
    pre, term = schema.precondition, lambda t: binding.get(t, t)
    out = [str(a.substitute(binding)) for a in pre.positive if a.substitute(binding) not in state]
    out += [f"(not {a.substitute(binding)})" for a in pre.negative if a.substitute(binding) in state]
    out += [f"(= {term(x)} {term(y)})" for x, y in pre.equal if term(x) != term(y)]
    out += [f"(not (= {term(x)} {term(y)}))" for x, y in pre.not_equal if term(x) == term(y)]
    return tuple(out)


def _expected_successor(task: Task, state, step):
    """Apply ``step`` by substituting the schema directly (an independent reading of PDDL)."""
    assert not _unsatisfied(task, state, step)
    schema, binding = _binding(task, step)
    return (state - {a.substitute(binding) for a in schema.delete}) | {a.substitute(binding) for a in schema.add}


def _junk_steps(task: Task):
    """Steps mixing well-formed ones (right name and arity) with junk names, objects and arities."""
    objects = st.sampled_from(sorted(task.objects))
    well_formed = st.sampled_from(sorted(task.domain.actions.values(), key=lambda a: a.name)).flatmap(
        lambda a: st.lists(objects, min_size=a.arity, max_size=a.arity).map(lambda args: (a.name, *args))
    )
    names = st.sampled_from([*task.domain.actions, *(n.upper() for n in task.domain.actions), "junk", ""])
    junk = st.tuples(names, st.lists(st.sampled_from([*task.objects, "nobody", "R1"]), max_size=4))
    return st.one_of(well_formed, junk.map(lambda s: (s[0], *s[1])))


def _typed_ground_steps(task: Task) -> list[Step]:
    """Every well-typed ground step of a small task."""
    out = []
    for schema in task.domain.actions.values():
        candidates = [[o for o, t in task.objects.items() if task.domain.is_subtype(t, p.type)] for p in schema.parameters]
        out += [Step(schema.name, args) for args in itertools.product(*candidates)]
    return out


@st.composite
def _plans(draw, task: Task):
    """A random walk through applicable steps, then a tail of random (mostly junk) steps."""
    ground, state, plan = _typed_ground_steps(task), task.problem.init, []
    for choice in draw(st.lists(st.integers(0, 10**6), max_size=10)):
        applicable = [g for g in ground if not _unsatisfied(task, state, g)]
        if not applicable:
            break
        step = applicable[choice % len(applicable)]
        plan.append(step)
        state = _expected_successor(task, state, step)
    return [*plan, *draw(st.lists(_junk_steps(task), max_size=4))]


def _check_invariants(task: Task, steps: list) -> None:
    plan = Plan.of(steps)
    result = PlanValidator(task).validate(plan)
    assert result.steps == len(plan) and 0 <= result.executed <= result.steps
    assert len(result.states) == result.executed + 1
    assert result.states[0] == task.problem.init
    for i in range(result.executed):
        assert result.states[i + 1] == _expected_successor(task, result.states[i], plan[i])
    if result.valid:
        assert result.first_failure is None and result.executed == result.steps
    else:
        failure = result.first_failure
        assert failure.index == result.executed and failure.action == plan[failure.index]
        if failure.kind is FailureKind.PRECONDITION:
            assert failure.unsatisfied == _unsatisfied(task, result.final_state, failure.action)
    goal = task.problem.goal
    if result.success:
        assert set(goal.positive) <= result.final_state and not set(goal.negative) & result.final_state
    assert result.goal_reached == (not result.missing_goals)
    assert 0.0 <= result.progress_score <= 1.0 and 0.0 <= result.goal_fraction <= 1.0
    assert result.goal_fraction == goal_fraction(result.final_state, goal)
    assert result.progress_score == progress_score(result.final_state, goal)
    if task.domain.has_action_costs:
        assert result.cost >= 0.0
    else:
        assert result.cost == float(result.executed)


FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FUZZ
@given(_plans(TASK))
def test_fuzzed_robot_plans_are_self_consistent(steps):
    _check_invariants(TASK, steps)


#: small corpus problems (their typed ground steps are enumerated); the robot task above
#: covers negative preconditions and inequalities.
FUZZED_CORPUS = [
    "blocks/probBLOCKS-4-1.pddl",  # untyped STRIPS
    "hiking-sat14-strips/ptesting-1-2-7.pddl",  # types, equality
    "storage/p01.pddl",  # either-types, type hierarchy
    "transport-sat08-strips/p01.pddl",  # action costs
]


@pytest.fixture(scope="module", params=FUZZED_CORPUS)
def corpus_task(request, sct, ipc_corpus):
    problem = ipc_corpus / request.param
    domain = problem.parent / "domain.pddl"
    return sct.load_task(domain, problem)


@settings(FUZZ, max_examples=40)
@given(data=st.data())
def test_fuzzed_corpus_plans_are_self_consistent(corpus_task, data):
    _check_invariants(corpus_task, data.draw(_plans(corpus_task)))

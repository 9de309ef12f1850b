"""Grounding beyond STRIPS: normal form, conditional effects and layered axioms (issue 15).

Tasks are built from the model classes, so these tests pin the grounder alone; the reader
and the planners have tests of their own.  Every expectation is checked against the
semantics by breadth-first search over the compiled task.
"""

from __future__ import annotations

import pytest

from sct_sdk.errors import SctError
from sct_sdk.formulas import nnf
from sct_sdk.grounding import CompiledTask, SuccessorGenerator, compile_task
from sct_sdk.grounding.normalize import GENERATED, normalize
from sct_sdk.model import (
    ActionSchema,
    And,
    Axiom,
    Condition,
    ConditionalEffect,
    Domain,
    Equals,
    Exists,
    Forall,
    Imply,
    Not,
    Or,
    PredicateDef,
    Problem,
    Step,
    Task,
)

from .adl_tasks import HOME_GOAL, A, P, bfs, briefcase_task


def briefcase(goal: Condition) -> Task:
    """The shared briefcase task, its objects starting at p1 and p2."""
    return briefcase_task(goal, {"a": "p1", "b": "p2"})


def test_nnf_pushes_negations_to_atoms():
    f = Not(And((A("p"), Imply(A("q"), Exists((P("?x"),), A("r", "?x"))))))
    assert nnf(f) == Or((Not(A("p")), And((A("q"), Forall((P("?x"),), Not(A("r", "?x")))))))
    assert nnf(Not(Not(Equals("?a", "?b")))) == Equals("?a", "?b")


def test_a_forall_goal_becomes_a_negated_derived_atom():
    normal = normalize(briefcase(HOME_GOAL))
    (derived,) = normal.goal.negative
    assert derived.predicate.startswith(GENERATED + "forall") and derived.args == ()
    assert not normal.goal.positive
    # exists ?x (not (at ?x home) or (in ?x)): the disjunction is one rule per disjunct
    heads = {ax.head.predicate for ax in normal.axioms}
    assert derived.predicate in heads and len(normal.axioms) == 3


def test_conditional_effects_fire_on_the_state_before_the_step():
    c = compile_task(briefcase(HOME_GOAL))
    assert not c.is_strips and c.conditional
    plan = bfs(c)
    assert [str(s) for s in plan] == ["(move home p1)", "(put-in a p1)", "(move p1 p2)", "(put-in b p2)",
                                      "(move p2 home)", "(take-out a)", "(take-out b)"]
    states, _ = c.simulate(plan)
    after = c.to_state(states[5])  # after the last move: both things came home with the case
    assert {A("at", "a", "home"), A("at", "b", "home")} <= after
    assert not any(a.predicate.startswith(GENERATED) for a in after)  # derived atoms stay out of states
    move = c.operator(Step("move", ("p2", "home")))
    add, delete = c.fired(move, states[4])
    assert c.fluents(add) == {A("bat", "home"), A("at", "a", "home"), A("at", "b", "home")}
    assert c.fluents(delete) == {A("bat", "p2"), A("at", "a", "p2"), A("at", "b", "p2")}


def test_a_universal_effect_without_condition_applies_to_every_object():
    task = briefcase(Condition((A("at", "a", "p2"), A("at", "b", "p2"))))
    move = task.domain.actions["move"]
    everything = ConditionalEffect((P("?o", "obj"),), Condition(), (A("at", "?o", "?t"),), (A("at", "?o", "?f"),))
    actions = {**task.domain.actions, "move": ActionSchema(move.name, move.parameters, move.precondition, move.add,
                                                           move.delete, conditional=(everything,))}
    teleport = Task(Domain("briefcase", (), task.domain.types, {}, task.domain.predicates, {}, actions), task.problem)
    c = compile_task(teleport)
    # an unconditional universal effect puts every object at ?t, wherever it was
    plan = bfs(c)
    assert [str(s) for s in plan] == ["(move home p2)"]
    final = c.to_state(c.simulate(plan)[0][-1])
    assert {A("at", "a", "p2"), A("at", "b", "p2"), A("at", "a", "p1")} <= final  # (at a p1) was not ?f


def reachability_task(blocked: bool) -> Task:
    """Go from s to t along edges; a derived, recursive (path ?x ?y); the move needs a path."""
    types = {"object": None, "node": "object"}
    predicates = {"edge": PredicateDef("edge", (P("?x", "node"), P("?y", "node"))),
                  "path": PredicateDef("path", (P("?x", "node"), P("?y", "node"))),
                  "open": PredicateDef("open", (P("?x", "node"),)),
                  "at": PredicateDef("at", (P("?x", "node"),)),
                  "stuck": PredicateDef("stuck", (P("?x", "node"),))}
    path = (
        Axiom(A("path", "?x", "?y"), (P("?x", "node"), P("?y", "node")),
              Condition((A("edge", "?x", "?y"), A("open", "?y")))),
        Axiom(A("path", "?x", "?y"), (P("?x", "node"), P("?y", "node")),
              Condition(formulas=(Exists((P("?z", "node"),), And((A("path", "?x", "?z"), A("path", "?z", "?y")))),))),
        # stratified negation: stuck where no path leads anywhere
        Axiom(A("stuck", "?x"), (P("?x", "node"),),
              Condition(formulas=(Not(Exists((P("?y", "node"),), A("path", "?x", "?y"))),))),
    )
    actions = {
        "jump": ActionSchema("jump", (P("?x", "node"), P("?y", "node")),
                             Condition((A("at", "?x"), A("path", "?x", "?y")), (A("stuck", "?y"),)),
                             (A("at", "?y"),), (A("at", "?x"),)),
        "open-node": ActionSchema("open-node", (P("?x", "node"),), Condition(negative=(A("open", "?x"),)),
                                  (A("open", "?x"),)),
    }
    domain = Domain("paths", (), types, {}, predicates, {}, actions, axioms=path)
    nodes = {n: "node" for n in ("s", "m", "t", "u")}
    init = {A("edge", "s", "m"), A("edge", "m", "t"), A("edge", "t", "u"), A("at", "s"), A("open", "m"),
            A("open", "t")}
    if blocked:
        init.add(A("open", "u"))  # t leads on to u, so t is not stuck; u is
    return Task(domain, Problem("p", "paths", nodes, frozenset(init), Condition((A("at", "t"),))))


def test_recursive_axioms_are_evaluated_to_their_fixpoint():
    c = compile_task(reachability_task(blocked=True))
    assert any(layer.recursive for layer in c.axiom_layers)
    derived = c.derived_atoms(c.init)
    assert {A("path", "s", "t"), A("path", "s", "u"), A("stuck", "u")} <= derived
    assert A("stuck", "t") not in derived
    plan = bfs(c)
    assert [str(s) for s in plan] == ["(jump s t)"]  # one jump along the derived path


def test_negated_derived_preconditions_follow_the_lower_stratum():
    c = compile_task(reachability_task(blocked=False))  # u closed: t has no way on, so t is stuck
    assert A("stuck", "t") in c.derived_atoms(c.init)
    plan = bfs(c)  # jump s->t is refused while t is stuck; opening u first makes t a way through
    assert [str(s) for s in plan] == ["(open-node u)", "(jump s t)"]
    normal = normalize(reachability_task(blocked=False))
    assert normal.strata["stuck"] > normal.strata["path"]


def test_axioms_that_negate_themselves_are_refused():
    task = reachability_task(blocked=True)
    bad = Axiom(A("stuck", "?x"), (P("?x", "node"),), Condition(negative=(A("stuck", "?x"),)))
    domain = Domain("paths", (), task.domain.types, {}, task.domain.predicates, {}, task.domain.actions,
                    axioms=(*task.domain.axioms, bad))
    with pytest.raises(SctError, match="'stuck' depends on its own negation"):
        compile_task(Task(domain, task.problem))


def test_disjunctive_preconditions_and_empty_disjunctions():
    task = briefcase(Condition((A("in", "a"),)))
    put = task.domain.actions["put-in"]
    either = Or((A("at", "?o", "?l"), Equals("?l", "home")))  # home is where you can conjure anything
    put_or = ActionSchema(put.name, put.parameters,
                          Condition((A("bat", "?l"),), (A("in", "?o"),), formulas=(either,)), put.add)
    never = ActionSchema("never", (), Condition(formulas=(Or(()),)), (A("in", "a"),))
    actions = {**task.domain.actions, "put-in": put_or, "never": never}
    c = compile_task(Task(Domain("briefcase", (), task.domain.types, {}, task.domain.predicates, {}, actions),
                          task.problem))
    assert Step("never") not in c._step_index  # (or) is false: the action is never applicable
    assert [str(s) for s in bfs(c)] == ["(put-in a home)"]


def test_strips_tasks_compile_without_adl_structures():
    task = briefcase(Condition((A("at", "a", "home"),)))
    strips_actions = {k: ActionSchema(v.name, v.parameters, v.precondition, v.add, v.delete)
                      for k, v in task.domain.actions.items()}
    c = compile_task(Task(Domain("b", (), task.domain.types, {}, task.domain.predicates, {}, strips_actions),
                          task.problem))
    assert c.is_strips and c.conditional == () and c.axiom_layers == () and c.relaxed is c


def test_the_relaxed_view_adds_effects_and_axioms_as_operators():
    c = compile_task(briefcase(HOME_GOAL))
    view = c.relaxed
    n_effects = sum(len(e) for e in c.conditional)
    n_axioms = sum(len(layer.rules) for layer in c.axiom_layers)
    assert view.n_operators == c.n_operators + n_effects + n_axioms
    assert view.relaxed_origin[:c.n_operators] == tuple(range(c.n_operators))
    assert view.relaxed_origin[c.n_operators + n_effects:] == (-1,) * n_axioms
    assert all(view.cost[o] == 0.0 for o in range(c.n_operators + n_effects, view.n_operators))
    assert not view.goal_neg & c.derived_mask  # negated derived goals are relaxed away


def random_walk_agrees_with_full_derivation(c: CompiledTask, seed: int, steps: int = 40) -> int:
    """Walk at random; after every step the incremental re-derivation inside ``apply`` must
    equal deriving the successor from scratch.  Returns the number of steps taken."""
    import random

    rng = random.Random(seed)
    successors = SuccessorGenerator(c)
    state, taken = c.init, 0
    assert state == c.derive(state)
    for _ in range(steps):
        ops = successors.applicable(state)
        if not ops:
            break
        state = c.apply(rng.choice(ops), state)
        assert state == c.derive(state)
        taken += 1
    return taken


@pytest.mark.parametrize("seed", range(5))
def test_incremental_derivation_equals_derivation_from_scratch(seed):
    for task in (reachability_task(True), reachability_task(False), briefcase(HOME_GOAL)):
        random_walk_agrees_with_full_derivation(compile_task(task), seed)


# (folding's axioms are over static predicates only: folded at grounding, see test_grounding_axioms)
@pytest.mark.parametrize("name", ["openstacks-opt08-adl/p02.pddl", "openstacks-opt08-adl/p03.pddl",
                                  "recharging-robots-opt23-adl/p05.pddl"])
def test_incremental_derivation_on_corpus_axioms(name, adl_corpus):
    from sct_sdk import Sct

    root = adl_corpus
    c = compile_task(Sct().load_task(root / name.split("/")[0] / "domain.pddl", root / name))
    assert c.axiom_layers
    assert sum(random_walk_agrees_with_full_derivation(c, seed, 25) for seed in range(3)) > 0



"""Derived atoms at grounding and after each step: static derived predicates folded
into static atoms, layers by strongly connected component, generated atoms nobody needs
dropped, and the incremental (delete-and-rederive) update of recursive layers.

Each optimisation is checked against the grounder without it (patched out) on the same
task: the same applicable steps, successor states, derived atoms and plans.
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path

import pytest

from sct_sdk import Sct
from sct_sdk.corpus import read_corpus
from sct_sdk.grounding import CompiledTask, SuccessorGenerator, compile_task
from sct_sdk.grounding import compile as grounder
from sct_sdk.grounding.compiled import AxiomLayer
from sct_sdk.grounding.normalize import GENERATED
from sct_sdk.model import (
    ActionSchema,
    And,
    Axiom,
    Condition,
    Domain,
    Exists,
    Not,
    PredicateDef,
    Problem,
    Step,
    Task,
)

from .adl_tasks import A, P, bfs
from .test_conformance_val import VALIDATE, ipc_steps
from .test_grounding_adl import random_walk_agrees_with_full_derivation
from .test_validator_adl import val_verdicts

CORPUS = Path(__file__).resolve().parents[1] / "corpus" / "adl-derived"
ENTRIES = {e.id: e for e in read_corpus(CORPUS)}


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


def corpus_task(sct: Sct, problem: str) -> Task:
    entry = ENTRIES[problem]
    return sct.load_task(entry.domain_file, entry.problem_file)


def unfolded(task: Task, monkeypatch) -> CompiledTask:
    """``task`` compiled with no derived predicate taken for static and no generated atom dropped."""
    with monkeypatch.context() as m:
        m.setattr(grounder, "_static_predicates", lambda normal, fluents: frozenset())
        m.setattr(grounder, "_prune_generated", lambda *args: None)
        return compile_task(task)


def seen(c: CompiledTask, state: int) -> frozenset:
    """A state as users see it: its atoms and its derived atoms but the grounder's own."""
    return c.to_state(state) | {a for a in c.derived_atoms(state) if not a.predicate.startswith(GENERATED)}


def assert_same_walks(a: CompiledTask, b: CompiledTask, seeds=range(3), steps: int = 40) -> None:
    """Random walks through both tasks at once: the same applicable steps, states and goals."""
    succ_a, succ_b = SuccessorGenerator(a), SuccessorGenerator(b)
    for seed in seeds:
        rng, sa, sb = random.Random(seed), a.init, b.init
        for _ in range(steps):
            assert seen(a, sa) == seen(b, sb)
            assert a.is_goal(sa) == b.is_goal(sb)
            ops = {a.steps[o]: o for o in succ_a.applicable(sa)}
            assert set(ops) == {b.steps[o] for o in succ_b.applicable(sb)}
            if not ops:
                break
            step = rng.choice(sorted(ops, key=str))
            sa, sb = a.apply(ops[step], sa), b.apply(b.operator(step), sb)


def paths_task() -> Task:
    """Static derived predicates in three strata: ``path`` the transitive closure of the static
    ``edge``, ``stuck`` a node with no path on (the negation of a static derived atom, which
    relaxed reachability over-approximates: it ignores negations), ``safe`` a node not stuck.
    A jump needs a path to a node that is not stuck; the goal a safe node that is not stuck."""
    node, pair = (P("?x", "node"),), (P("?x", "node"), P("?y", "node"))
    predicates = {name: PredicateDef(name, pair if name in ("edge", "path") else node)
                  for name in ("edge", "path", "at", "stuck", "safe")}
    axioms = (
        Axiom(A("path", "?x", "?y"), pair, Condition((A("edge", "?x", "?y"),))),
        Axiom(A("path", "?x", "?y"), pair, Condition(formulas=(
            Exists((P("?z", "node"),), And((A("edge", "?x", "?z"), A("path", "?z", "?y")))),))),
        Axiom(A("stuck", "?x"), node, Condition(formulas=(Not(Exists((P("?y", "node"),), A("path", "?x", "?y"))),))),
        Axiom(A("safe", "?x"), node, Condition(negative=(A("stuck", "?x"),))),
    )
    jump = ActionSchema("jump", pair, Condition((A("at", "?x"), A("path", "?x", "?y")), (A("stuck", "?y"),)),
                        (A("at", "?y"),), (A("at", "?x"),))
    domain = Domain("paths", (), {"object": None, "node": "object"}, {}, predicates, {}, {"jump": jump},
                    axioms=axioms)
    edges = {("s", "m"), ("m", "t"), ("t", "s"), ("m", "u"), ("v", "s")}
    init = frozenset({A("at", "s"), *(A("edge", x, y) for x, y in edges)})
    goal = Condition((A("at", "t"), A("safe", "t")), (A("stuck", "t"),))
    return Task(domain, Problem("p", "paths", {n: "node" for n in "smtuv"}, init, goal))


def test_static_derived_atoms_are_evaluated_exactly_and_folded(monkeypatch):
    task = paths_task()
    c = compile_task(task)
    closure = {(x, y) for x in "smtv" for y in "smtu"}  # every node reaches s, m, t, u; none reaches v
    expected = ({A("path", x, y) for x, y in closure} | {A("stuck", "u")}
                | {A("safe", x) for x in "smtv"})
    assert {a for a in c.static_derived if not a.predicate.startswith(GENERATED)} == expected
    assert c.static_derived <= c.static_atoms
    assert not any(a.predicate in ("path", "stuck", "safe") for a in c.atoms)  # no bits
    # no derived atom changes: the task is STRIPS; the jumps to u (stuck) are not grounded
    # (nor those from v: nothing leads there)
    assert c.is_strips and c.axiom_layers == () and c.derived_mask == 0
    assert {str(s) for s in c.steps} == {f"(jump {x} {y})" for x, y in closure if y != "u" and x != "v"}
    assert c.goal_reachable and c.goal_pos == 1 << c.atom_index(A("at", "t")) and c.goal_neg == 0
    # users still see the folded atoms among the derived ones, never in a state's atoms
    assert expected <= c.derived_atoms(c.init) and not expected & c.to_state(c.init)
    plain = unfolded(task, monkeypatch)
    assert plain.axiom_layers and not plain.static_derived
    assert [str(s) for s in bfs(c)] == [str(s) for s in bfs(plain)] == ["(jump s t)"]
    assert_same_walks(c, plain)


@pytest.mark.parametrize("problem", ["signals/p02.pddl", "power/p02.pddl", "dining/p02.pddl"])
def test_folding_and_pruning_keep_the_semantics_of_the_corpus(sct, problem, monkeypatch):
    task = corpus_task(sct, problem)
    c, plain = compile_task(task), unfolded(task, monkeypatch)
    assert_same_walks(c, plain)
    assert len(c.atoms) < len(plain.atoms) or problem.startswith("dining")  # dining has nothing static
    if problem.startswith("signals"):  # the closure of the static links: no bits, in no layer
        leads_to = {a for a in c.static_derived if a.predicate == "leads-to"}
        assert leads_to == {a for a in plain.derived_atoms(plain.init) if a.predicate == "leads-to"} != set()
        assert not any(layer.recursive for layer in c.axiom_layers)


def test_generated_atoms_that_nothing_uses_are_dropped(sct):
    """power: ``close-switch ?w ?a ?b`` needs ``(imply (fed ?a) (not (reaches-fault ?b)))``, a
    generated atom per pair of lines; only the pairs some switch joins are kept."""
    c = compile_task(corpus_task(sct, "power/p03.pddl"))
    used = c.goal_pos | c.goal_neg
    for o in range(c.n_operators):
        used |= c.pre[o] | c.neg[o]
        for cond, cond_neg, _, _ in c.conditional[o] if c.conditional else ():
            used |= cond | cond_neg
    for layer in c.axiom_layers:
        for body, body_neg, _ in layer.rules:
            used |= body | body_neg
    generated = {i for i, a in enumerate(c.atoms) if a.predicate.startswith(GENERATED)}
    assert generated and all(used >> i & 1 for i in generated)


def test_layers_are_the_components_of_the_dependency_graph(sct):
    """power: ``joined``, ``fed`` and ``reaches-fault`` share a stratum; ``fed`` and
    ``reaches-fault`` recurse, each alone in its layer, ``joined`` is in a one-pass layer."""
    c = compile_task(corpus_task(sct, "power/p02.pddl"))
    predicates = [{c.atoms[head.bit_length() - 1].predicate for _, _, head in layer.rules} for layer in c.axiom_layers]
    recursive = [p for p, layer in zip(predicates, c.axiom_layers) if layer.recursive]
    assert sorted(map(sorted, recursive)) == [["fed"], ["reaches-fault"]]
    assert any("joined" in p and not layer.recursive for p, layer in zip(predicates, c.axiom_layers))
    # each layer comes after the layers of the derived atoms its rules use
    done = 0
    for layer in c.axiom_layers:
        heads = 0
        for _, _, head in layer.rules:
            heads |= head
        for body, body_neg, _ in layer.rules:
            assert not (body | body_neg) & c.derived_mask & ~(done | heads)
        done |= heads


def test_a_recursive_layer_is_updated_only_when_an_atom_it_uses_changed(sct, monkeypatch):
    """Opening a breaker changes what is ``fed``, but no rule of ``reaches-fault`` mentions it."""
    c = compile_task(corpus_task(sct, "power/p02.pddl"))
    calls: list[AxiomLayer] = []
    update = AxiomLayer._update_recursive
    monkeypatch.setattr(AxiomLayer, "_update_recursive", lambda self, *args: calls.append(self) or update(self, *args))
    (fed,) = (layer for layer in c.axiom_layers if layer.recursive and _heads(c, layer) == {"fed"})
    state = c.apply(c.operator(Step("open", ("cb1",))), c.init)
    assert calls == [fed] and state == c.derive(state)
    assert c.derived_atoms(c.init) - c.derived_atoms(state) >= {A("fed", "l1-4")}


def _heads(c: CompiledTask, layer: AxiomLayer) -> set[str]:
    return {c.atoms[head.bit_length() - 1].predicate for _, _, head in layer.rules}


def naive_derive(c: CompiledTask, state: int) -> int:
    """Derived atoms by the textbook fixpoint: every rule of a stratum until nothing changes."""
    state &= ~c.derived_mask
    for layer in c.axiom_layers:
        while True:
            before = state
            for body, body_neg, head in layer.rules:
                if state & body == body and not state & body_neg:
                    state |= head
            if state == before:
                break
    return state


@pytest.mark.parametrize("problem", sorted(ENTRIES))
def test_incremental_update_equals_derivation_from_scratch(sct, problem):
    """On random walks, ``apply``'s update (delete-and-rederive in recursive layers) equals
    ``derive`` from scratch, which equals the textbook fixpoint."""
    c = compile_task(corpus_task(sct, problem))
    rng, successors = random.Random(problem), SuccessorGenerator(c)
    for seed in range(2):
        assert random_walk_agrees_with_full_derivation(c, rng.randrange(1 << 30), 30) > 0
    state = c.init
    for _ in range(30):
        assert c.derive(state) == naive_derive(c, state) == state
        ops = successors.applicable(state)
        if not ops:
            break
        state = c.apply(rng.choice(ops), state)


def test_corpus_axioms_over_static_predicates_fold_into_strips(adl_corpus):
    """folding (IPC 2023): every derived predicate is over static ones: the task compiles to
    STRIPS, and the reference plan reaches the goal."""
    entry = next(e for e in read_corpus(adl_corpus) if e.id == "folding-opt23-adl/p01.pddl")
    c = compile_task(Sct().load_task(entry.domain_file, entry.problem_file))
    assert c.is_strips and c.static_derived
    states, _ = c.simulate(ipc_steps(entry.reference["plan"]))
    assert c.is_goal(states[-1])


def test_the_layers_are_the_same_whatever_the_hash_seed():
    """Relaxed reachability walks the initial state in sorted order, so the ground rules (and
    with them the heuristics' tie-breaking) come in the same order in every process."""
    entry = ENTRIES["power/p03.pddl"]
    code = ("import sys; from sct_sdk import Sct; from sct_sdk.grounding import compile_task; "
            "c = compile_task(Sct().load_task(sys.argv[1], sys.argv[2])); "
            "print(hash(tuple((layer.rules, layer.recursive) for layer in c.axiom_layers)))")
    outputs = {subprocess.run([sys.executable, "-c", code, str(entry.domain_file), str(entry.problem_file)],
                              capture_output=True, text=True, check=True,
                              env={**os.environ, "PYTHONHASHSEED": seed}).stdout for seed in ("1", "2")}
    assert len(outputs) == 1


@pytest.mark.parametrize("problem", ["signals/p03.pddl", *(pytest.param(p, marks=pytest.mark.slow) for p in (
    "signals/p04.pddl", "signals/p05.pddl", "power/p05.pddl", "blocks-axioms/p05.pddl"))])
def test_the_problems_once_out_of_reach_are_solved_with_valid_plans(sct, problem, tmp_path):
    """Recomputing ``leads-to`` (signals) and every ``fed`` (power) after each step, gbfs ran
    out of 30 s on these (blocks-axioms p05 took 9 s); the plans satisfy sct and VAL."""
    entry, task = ENTRIES[problem], corpus_task(sct, problem)
    result = sct.solve(task, planner="gbfs", timeout_s=30)
    assert result.solved, result.message
    assert sct.validate(task, result.plan).success
    if VALIDATE is not None:
        verdict = val_verdicts(entry.domain_file, entry.problem_file, {"plan": list(result.plan.steps)}, tmp_path)
        assert verdict["plan"]["valid"]

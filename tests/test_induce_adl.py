"""Domain induction on ADL domains (issue 15): language models write ``forall``, ``when``, ``or``
and ``:derived`` rules; the replay, behaviour and pruning checks accept such domains.

Demonstrations are recorded from a known domain: a STRIPS block world that keeps ``clear`` by
its effects (so ``clear`` is observed), and the briefcase of ``test_cot_adl`` whose ``move``
carries what is in the case (a conditional effect).
"""

from __future__ import annotations

import json

import pytest

from sct_induce import InductionOptions, induce, load_input
from sct_induce.behaviour import compare_behaviour
from sct_induce.checks import DomainChecker
from sct_induce.demos import record_demonstration
from sct_induce.problems import build_problem
from sct_induce.prune import candidates, formula_predicates
from sct_sdk import Sct
from sct_sdk.model import Atom, Plan, Problem, Task

from .test_cot_adl import BRIEFCASE_PLAN, briefcase_task
from .test_induce import ScriptedModel

SCT = Sct()

#: the truth: ``clear`` is maintained by the effects (STRIPS).
STRIPS_BLOCKS = """(define (domain sblocks) (:requirements :strips :typing :equality)
 (:types block)
 (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block))
 (:action move :parameters (?x - block ?y - block ?z - block)
   :precondition (and (on ?x ?y) (clear ?x) (clear ?z) (not (= ?x ?z)))
   :effect (and (on ?x ?z) (clear ?y) (not (on ?x ?y)) (not (clear ?z))))
 (:action to-table :parameters (?x - block ?y - block)
   :precondition (and (on ?x ?y) (clear ?x))
   :effect (and (ontable ?x) (clear ?y) (not (on ?x ?y))))
 (:action from-table :parameters (?x - block ?z - block)
   :precondition (and (ontable ?x) (clear ?x) (clear ?z) (not (= ?x ?z)))
   :effect (and (on ?x ?z) (not (ontable ?x)) (not (clear ?z)))))"""

#: what a model writes instead: ``clear`` derived; ``heavy`` occurs only in the rule's body.
DERIVED_BLOCKS = """(define (domain dblocks) (:requirements :adl :derived-predicates)
 (:types block)
 (:predicates (on ?x - block ?y - block) (ontable ?x - block) (clear ?x - block) (heavy ?x - block))
 (:derived (clear ?x - block) (and (not (heavy ?x)) (not (exists (?y - block) (on ?y ?x)))))
 (:action move :parameters (?x - block ?y - block ?z - block)
   :precondition (and (on ?x ?y) (clear ?x) (clear ?z) (not (= ?x ?z)))
   :effect (and (on ?x ?z) (not (on ?x ?y))))
 (:action to-table :parameters (?x - block ?y - block)
   :precondition (and (on ?x ?y) (clear ?x))
   :effect (and (ontable ?x) (not (on ?x ?y))))
 (:action from-table :parameters (?x - block ?z - block)
   :precondition (and (ontable ?x) (clear ?x) (clear ?z) (not (= ?x ?z)))
   :effect (and (on ?x ?z) (not (ontable ?x)))))"""

#: the rule reads ``on`` the wrong way round: "nothing under ?x".
WRONG_RULE = DERIVED_BLOCKS.replace("(on ?y ?x)))))", "(on ?x ?y)))))")

OBJECTS = {x: "block" for x in "abc"}


def _atoms(*atoms: str) -> frozenset[Atom]:
    return frozenset(Atom(p, tuple(args)) for p, *args in (a.split() for a in atoms))


def _block_source():
    truth = SCT.parse_domain(STRIPS_BLOCKS)

    def record(name, init, plan):
        task = Task(truth, Problem(name, "sblocks", OBJECTS, _atoms(*init)))
        return record_demonstration(SCT, task, Plan.of([s.split() for s in plan]), name)

    demos = [record("demo-1", ("on c a", "ontable a", "ontable b", "clear c", "clear b"),
                    ("to-table c a", "from-table b c", "from-table a b")),
             record("demo-2", ("on a b", "ontable b", "ontable c", "clear a", "clear c"), ("move a b c",))]
    return truth, load_input("Blocks moved by one arm.", json.dumps({"demonstrations": demos}))


def test_observed_atoms_of_a_derived_predicate_are_computed_not_stated():
    _, source = _block_source()
    domain = SCT.parse_domain(DERIVED_BLOCKS)
    demo = source.demonstrations[0]
    assert Atom("clear", ("c",)) in demo.states[0]  # observed
    problem = build_problem(domain, demo.as_problem(), demo.actions)
    assert not any(a.predicate == "clear" for a in problem.init)


def test_a_derived_predicate_replays_as_the_observed_one_and_a_wrong_rule_does_not():
    _, source = _block_source()
    checker = DomainChecker(SCT, source)
    assert checker.check(SCT.parse_domain(DERIVED_BLOCKS)) == []
    errors = checker.check(SCT.parse_domain(WRONG_RULE))
    assert [e.kind for e in errors] == ["replay", "replay"]
    assert errors[0].message == (
        "demonstration 'demo-1' does not replay: the domain's derived-predicate rules do not give the observed "
        "initial state: the domain makes true (clear a), which is not observed and misses the observed (clear c)")


def test_behaviour_compares_derived_atoms_with_maintained_ones():
    truth, source = _block_source()
    spec = source.demonstrations[0].as_problem()
    derived = SCT.parse_domain(DERIVED_BLOCKS)
    reference = Task(truth, build_problem(truth, spec))
    candidate = Task(derived, build_problem(derived, spec))
    comparison = compare_behaviour(reference, candidate)
    assert comparison.same and comparison.complete and comparison.states > 10
    # the briefcase without its conditional effect no longer carries what is inside
    task = briefcase_task()
    import dataclasses

    move = task.domain.actions["move"]
    plain = dataclasses.replace(task.domain, actions={**task.domain.actions,
                                                      "move": dataclasses.replace(move, conditional=())})
    comparison = compare_behaviour(task, Task(plain, task.problem))
    assert not comparison.same and "allows" in comparison.difference


def test_predicates_in_formulas_and_rule_bodies_are_no_removal_candidates():
    domain = SCT.parse_domain(DERIVED_BLOCKS)
    assert formula_predicates(domain) == {"on", "heavy"}
    kinds = [(r.kind, r.action, r.literal) for r in candidates(domain)]
    predicates = [literal for kind, _, literal in kinds if kind == "predicate"]
    assert predicates == ["ontable", "clear"]
    assert kinds[-1][0] == "axiom" and kinds[-1][2].startswith("(:derived (clear ?x)")
    # removing the derived predicate removes its rule and the literals that use it
    removal = next(r for r in candidates(domain) if r.key == ("predicate", None, "clear"))
    smaller = removal.apply(domain)
    assert not smaller.axioms and "clear" not in smaller.predicates
    assert all("clear" not in str(a) for s in smaller.actions.values() for a in s.precondition.positive)


def test_conditional_effects_and_formulas_are_removal_candidates_of_their_own():
    domain = briefcase_task().domain
    kinds = [(r.kind, r.action, r.literal) for r in candidates(domain)]
    effect = "(forall (?o - obj) (when (in ?o) (and (at ?o ?t) (not (at ?o ?f)))))"
    assert ("effect", "move", f"(at ?o ?t) of {effect}") in kinds
    assert ("effect-condition", "move", f"(in ?o) of {effect}") in kinds
    # dropping both literals of the conditional effect drops the effect
    first = next(r for r in candidates(domain) if r.key == ("effect", "move", f"(at ?o ?t) of {effect}"))
    once = first.apply(domain)
    second = next(r for r in candidates(once) if r.kind == "effect" and r.literal.startswith("(not (at ?o ?f)) of"))
    assert second.apply(once).actions["move"].conditional == ()


@pytest.mark.parametrize("text", [DERIVED_BLOCKS], ids=["derived"])
def test_the_loop_accepts_a_derived_predicate_domain_and_pruning_keeps_what_formulas_use(text):
    _, source = _block_source()
    model = ScriptedModel(text)
    result = induce(SCT, model, source, InductionOptions(max_repairs=0))
    assert result.status == "success", result.message
    domain = result.domain
    # heavy occurs only in the rule's body: it is used, so pruning keeps it; so are on and clear
    assert {"on", "clear", "heavy"} <= set(domain.predicates) and domain.axioms
    assert SCT.parse_domain(result.domain_text, "pruned.pddl") == domain
    rejected = {(r["kind"], r["literal"]) for r in result.pruning.rejected}
    assert ("predicate", "clear") in rejected and not any(r[1] == "heavy" for r in rejected)


def test_the_loop_induces_a_conditional_effect_domain_from_its_demonstration():
    truth = briefcase_task()
    demo = record_demonstration(SCT, truth, BRIEFCASE_PLAN, "fetch")
    source = load_input("A briefcase carries what is in it.", json.dumps({"demonstrations": [demo]}))
    result = induce(SCT, ScriptedModel(SCT.write_domain(truth.domain)), source, InductionOptions(max_repairs=0))
    assert result.status == "success", result.message
    move = result.domain.actions["move"]
    assert move.conditional and {"at", "bat", "in"} <= set(result.domain.predicates)
    # every removal of the conditional effect's parts was tried and rejected by the replay
    rejected = [r for r in result.pruning.rejected if r["kind"] in ("effect", "effect-condition")
                and " of (forall" in r["literal"]]
    assert rejected and all(r["reason"].startswith("demonstration 'fetch' does not replay") for r in rejected)
    # the pruned domain still replays the demonstration
    assert DomainChecker(SCT, source).check(result.domain) == []


def test_the_generation_prompt_allows_adl():
    from sct_induce.prompts import generation_prompt

    _, source = _block_source()
    assert ":adl (or, imply, exists, forall, when) and :derived-predicates" in generation_prompt(source)


def test_random_walk_samples_of_a_derived_predicate_domain_join_the_checks():
    from sct_induce.checks import CheckOptions

    _, source = _block_source()
    check = CheckOptions(sampler="random-walk", samples=2, sampler_options={"max_length": 4})
    result = induce(SCT, ScriptedModel(DERIVED_BLOCKS), source, InductionOptions(max_repairs=0, check=check, prune=False))
    assert result.status == "success", result.message

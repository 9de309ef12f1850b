"""What people and language models write that is fine PDDL (or easily made so) parses."""

from __future__ import annotations

import pytest

from sct_pddl import parse_domain, parse_problem
from sct_sdk import Atom, Condition
from sct_sdk.errors import PDDLError

LLM_REPLY = """\
Sure! Here is the domain you asked for:

```pddl
;; Blocks world, one arm
(DEFINE (DOMAIN Blocks)
  (:REQUIREMENTS :STRIPS)            ; typing, negation and equality are used but not declared
  (:PREDICATES (On ?x - Block ?y - Block) (Clear ?x - Block) (HandEmpty) (Holding ?x - Block))
  (:TYPES Block)
  (:action Pick
    :parameters (?x - Block)
    :effect (and (Holding ?x) (not (HandEmpty))))
  (:action Stack
    :parameters (?x - Block ?y - Block)
    :precondition (and (Holding ?x) (Clear ?y) (not (= ?x ?y)) (not (On ?x ?y)))
    :effect (and (On ?x ?y) (not (Holding ?x)) (HandEmpty))))
```

And the problem:

```pddl
(define (PROBLEM Two) (:domain BLOCKS)
  (:objects A B - Block)
  (:INIT (Clear A) (Clear B) (HandEmpty))
  (:goal (AND (On A B))))
```
Let me know if you need anything else (or a bigger problem).
"""


def test_a_language_model_reply_with_fences_prose_and_upper_case():
    domain = parse_domain(LLM_REPLY, "reply.md")
    assert domain.name == "blocks"
    assert domain.requirements == (":equality", ":negative-preconditions", ":strips", ":typing")
    assert domain.types == {"object": None, "block": "object"}
    pick = domain.actions["pick"]
    assert pick.precondition == Condition()  # the missing :precondition is an empty one
    assert pick.add == (Atom("holding", ("?x",)),) and pick.delete == (Atom("handempty"),)
    stack = domain.actions["stack"]
    assert stack.precondition.not_equal == (("?x", "?y"),)
    assert stack.precondition.negative == (Atom("on", ("?x", "?y")),)
    problem = parse_problem(LLM_REPLY, domain, "reply.md")
    assert problem.name == "two" and problem.objects == {"a": "block", "b": "block"}
    assert problem.init == {Atom("clear", ("a",)), Atom("clear", ("b",)), Atom("handempty")}
    assert problem.goal.positive == (Atom("on", ("a", "b")),)


def test_variables_glued_to_names_and_either_types():
    text = """(define (domain z) (:types plane person city)
      (:predicates (at ?x - (either plane person) ?c - city) (plane ?p))
      (:action fly :parameters (?a - plane ?c - city) :precondition (plane?a) :effect (at ?a ?c)))"""
    domain = parse_domain(text)
    assert domain.predicates["at"].parameters[0].type == ("plane", "person")
    assert domain.actions["fly"].precondition.positive == (Atom("plane", ("?a",)),)


def test_a_type_declared_twice_takes_the_more_specific_parent():
    domain = parse_domain("(define (domain s) (:types area surface - object area - surface) (:predicates (p ?a - area)))")
    assert domain.types["area"] == "surface"
    with pytest.raises(PDDLError, match=r"<string>:1:71: type 'area' with two parents \('surface' and 'place'\)"):
        parse_domain("(define (domain s) (:types area surface place - object area - surface area - place))")


def test_number_typed_functions_and_action_costs():
    domain = parse_domain("""(define (domain c) (:requirements :typing)
      (:types loc) (:predicates (at ?l - loc))
      (:functions (total-cost) - number (dist ?a ?b - loc) - number)
      (:action go :parameters (?a ?b - loc) :precondition (at ?a)
        :effect (and (at ?b) (not (at ?a)) (increase (total-cost) (dist ?a ?b)))))""")
    assert domain.actions["go"].cost == Atom("dist", ("?a", "?b"))
    assert ":action-costs" in domain.requirements
    problem = parse_problem("""(define (problem q) (:domain c) (:objects x y - loc)
      (:init (at x) (= (dist x y) 2.5) (= (total-cost) 0)) (:goal (at y)) (:metric minimize (total-cost)))""", domain)
    assert problem.function_values == {Atom("dist", ("x", "y")): 2.5, Atom("total-cost"): 0.0}
    assert problem.metric == ("minimize", "(total-cost)")


def test_an_object_that_repeats_a_domain_constant():
    domain = parse_domain("(define (domain k) (:types robot) (:constants r1 - robot) (:predicates (idle ?r - robot)))")
    problem = parse_problem("(define (problem k1) (:domain k) (:objects r1 - robot r2 - robot) (:init (idle r1)) (:goal (idle r2)))", domain)
    assert problem.objects == {"r2": "robot"}
    with pytest.raises(PDDLError, match="repeats the domain constant 'r1' of type 'robot'"):
        parse_problem("(define (problem k1) (:domain k) (:objects r1 - object) (:init) (:goal (idle r1)))", domain)


def test_an_object_named_like_a_type_passes_the_tarski_check():
    domain = parse_domain("(define (domain t) (:types cart) (:predicates (free ?c - cart)))")
    problem = parse_problem("(define (problem t1) (:domain t) (:objects cart - cart) (:init) (:goal (free cart)))", domain)
    assert problem.objects == {"cart": "cart"}


def test_untyped_domain_keeps_strips_only():
    domain = parse_domain("(define (domain u) (:predicates (p ?x)) (:action a :parameters (?x) :precondition (p ?x) :effect (not (p ?x))))")
    assert domain.requirements == (":strips",)

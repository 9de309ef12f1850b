"""Every PDDL error names the file, line and column of the fault and says what is wrong."""

from __future__ import annotations

import pytest

from sct_pddl import parse_domain, parse_problem
from sct_sdk.errors import PDDLError, UnsupportedPDDLError

DOMAIN = """\
(define (domain bw)
  (:requirements :strips :typing)
  (:types block)
  (:predicates (on ?x - block ?y - block) (clear ?x - block) (handempty))
  (:action stack
    :parameters (?x - block ?y - block)
    :precondition (and (clear ?y) (not (= ?x ?y)))
    :effect (and (on ?x ?y) (not (clear ?y)))))
"""

PROBLEM = """\
(define (problem p) (:domain bw)
  (:objects a b - block)
  (:init (clear a) (clear b) (handempty))
  (:goal (on a b)))
"""


def domain_error(text: str, cls=PDDLError) -> str:
    with pytest.raises(cls) as info:
        parse_domain(text, "d.pddl")
    assert type(info.value) is cls
    return str(info.value)


def problem_error(text: str, cls=PDDLError) -> str:
    domain = parse_domain(DOMAIN, "d.pddl")
    with pytest.raises(cls) as info:
        parse_problem(text, domain, "p.pddl")
    assert type(info.value) is cls
    return str(info.value)


def test_the_base_texts_parse():
    domain = parse_domain(DOMAIN, "d.pddl")
    assert parse_problem(PROBLEM, domain, "p.pddl").goal.positive[0].args == ("a", "b")


@pytest.mark.parametrize("old, new, expected", [
    ("(clear ?y) (not", "(clear ?z) (not", "d.pddl:7:31: undeclared variable '?z' in action 'stack'"),
    ("(and (on ?x ?y)", "(and (above ?x ?y)", "d.pddl:8:19: undefined predicate 'above' in action 'stack'"),
    ("(clear ?y) (not", "(clear ?y ?x) (not", "d.pddl:7:24: wrong number of arguments for predicate 'clear' in action 'stack': expected 1, got 2"),
    ("(?x - block ?y", "(?x - brick ?y", "d.pddl:6:23: undefined type 'brick'"),
    ("(handempty))", "(handempty) (clear ?b))", "d.pddl:4:75: duplicate definition of predicate 'clear'"),
    ("(clear ?y) (not", "(clear table) (not", "d.pddl:7:31: undefined constant 'table' in action 'stack'"),
    (":effect (and", ":effekt (and", "d.pddl:8:5: unknown keyword ':effekt' in action 'stack'"),
    ("(:types block)", "(:typs block)", "d.pddl:3:3: unknown domain section ':typs'"),
    ("(:action stack", "(:action -", "d.pddl:5:12: expected an action name, found '-': a name starts with a letter"),
    ("(handempty))", "(handempty) (2nd ?x))", "d.pddl:4:75: expected a predicate name, found '2nd': a name starts with "
                                            "a letter"),
])
def test_domain_errors_are_located(old, new, expected):
    assert old in DOMAIN
    assert domain_error(DOMAIN.replace(old, new, 1)) == expected


def test_duplicate_action():
    text = DOMAIN[:-2] + "\n  (:action stack :parameters () :effect (handempty)))\n"
    assert domain_error(text) == "d.pddl:9:12: duplicate definition of action 'stack'"


def test_wrongly_typed_argument():
    text = DOMAIN.replace("(:types block)", "(:types block table)").replace("?y - block)\n    :pre", "?y - table)\n    :pre")
    assert domain_error(text) == ("d.pddl:7:31: '?y' of type table cannot be an argument of predicate 'clear' "
                                  "(expects block) in action 'stack'")


@pytest.mark.parametrize("old, new, expected", [
    ("(on a b)))", "(on a c)))", "p.pddl:4:16: undefined object 'c' in goal"),
    ("(clear a) (clear b)", "(clear a) (clear d)", "p.pddl:3:27: undefined object 'd' in init"),
    ("(handempty))", "(handempty a))", "p.pddl:3:30: wrong number of arguments for predicate 'handempty' in init: expected 0, got 1"),
    ("(on a b)))", "(over a b)))", "p.pddl:4:11: undefined predicate 'over' in goal"),
    ("a b - block", "a b a - block", "p.pddl:2:17: duplicate definition of object 'a'"),
    ("a b - block", "a b - brick", "p.pddl:2:19: undefined type 'brick'"),
    ("(:goal (on a b))", "(:goal (on ?x b))", "p.pddl:4:14: undeclared variable '?x' in goal"),
])
def test_problem_errors_are_located(old, new, expected):
    assert old in PROBLEM
    assert problem_error(PROBLEM.replace(old, new, 1)) == expected


def test_problem_without_goal():
    assert problem_error(PROBLEM.replace("\n  (:goal (on a b))", "")) == "p.pddl:1:1: the problem has no (:goal ...)"


def test_a_different_domain_name_in_the_problem_is_fine():
    domain = parse_domain(DOMAIN, "d.pddl")
    assert parse_problem(PROBLEM.replace("(:domain bw)", "(:domain blocks)"), domain).domain_name == "blocks"


# --- parentheses, empty and binary files -----------------------------------------------------------
def test_unclosed_action_is_found_by_the_action_after_it():
    text = DOMAIN.replace("(not (clear ?y)))))", "(not (clear ?y)))\n  (:action noop :parameters () :effect (handempty)))")
    assert domain_error(text) == ("d.pddl:5:3: unbalanced parentheses: this '(' is probably never closed "
                                  "(1 still open at the end of the file)")


def test_missing_close_at_the_end():
    assert domain_error(DOMAIN.rstrip()[:-1]) == (
        "d.pddl:1:1: unbalanced parentheses: this '(' is probably never closed (1 still open at the end of the file)")


def test_an_unclosed_atom_is_found_by_the_list_it_swallows():
    text = DOMAIN.replace("(on ?x - block ?y - block) ", "(on ?x - block ?y - block ")
    assert domain_error(text) == ("d.pddl:4:16: unbalanced parentheses: this '(' is probably never closed "
                                  "(1 still open at the end of the file)")


def test_an_unclosed_parameter_list_is_found_by_the_keyword_it_swallows():
    text = DOMAIN.replace("(?x - block ?y - block)\n", "(?x - block ?y - block\n")
    assert domain_error(text) == ("d.pddl:6:17: unbalanced parentheses: this '(' is probably never closed "
                                  "(1 still open at the end of the file)")


def test_stray_close_after_the_form():
    assert domain_error(DOMAIN + ")\n") == "d.pddl:9:1: unbalanced parentheses: stray ')' after the end of the (define ...) form"


def test_stray_close_inside_the_form():
    text = DOMAIN.replace("(:types block)", "(:types block))")
    assert domain_error(text) == ("d.pddl:3:17: unbalanced parentheses: this ')' closes its list too early, it seems "
                                  "(a stray ')' here or before it; the text has an unmatched ')' at 8:47)")


def test_stray_close_inside_an_action_is_found_by_what_follows_it():
    text = DOMAIN.replace("(clear ?y) (not (= ?x ?y)))", "(clear ?y)) (not (= ?x ?y)))")
    assert domain_error(text).startswith("d.pddl:7:34: unbalanced parentheses: this ')' closes its list too early")


@pytest.mark.parametrize("text", ["", "   \n\n", "; only a comment\n"])
def test_empty_file(text):
    assert domain_error(text) == "d.pddl:1:1: empty file: no (define ...) form"


def test_no_define_form():
    assert domain_error("Sorry, I cannot write PDDL.") == "d.pddl:1:1: no (define (domain ...) ...) form found"


def test_binary_junk_and_bad_utf8():
    assert domain_error("(define (domain x)\n  \x00\x01)") == "d.pddl:2:3: binary data: control character '\\x00'"
    with pytest.raises(PDDLError) as info:
        parse_domain(b"(define (domain x)\n (\xff\xfe))", "d.pddl")
    assert str(info.value) == "d.pddl:2:3: not UTF-8 text (binary data?)"
    assert domain_error("(define (domain x) \ufffd)") == "d.pddl:1:20: binary data: a character that is not UTF-8 text"


# --- the supported fragment --------------------------------------------------------------------------
@pytest.mark.parametrize("old, new", [
    ("(and (clear ?y) (not", "(and (or (clear ?y) (clear ?x)) (not"),
    ("(and (clear ?y) (not", "(and (forall (?z - block) (clear ?z)) (not"),
    ("(and (clear ?y) (not", "(and (exists (?z - block) (clear ?z)) (not"),
    ("(and (clear ?y) (not", "(and (imply (clear ?x) (clear ?y)) (not"),
    ("(and (on ?x ?y)", "(and (when (clear ?x) (on ?x ?y))"),
])
def test_adl_constructs_are_read(old, new):
    """Issue 15: or, forall, exists, imply and when are read (tests/test_pddl_adl.py has the details)."""
    domain = parse_domain(DOMAIN.replace(old, new, 1), "d.pddl")
    assert domain.adl_features


@pytest.mark.parametrize("old, new, expected", [
    ("(:action stack", "(:durative-action stack", "d.pddl:5:3: durative actions (:durative-action) is not supported"),
    ("(:action stack", "(:process stack", "d.pddl:5:3: processes (:process) is not supported"),
    ("(:action stack", "(:event stack", "d.pddl:5:3: events (:event) is not supported"),
    ("(and (clear ?y) (not", "(and (> (fuel) 1) (not", "d.pddl:7:25: numeric comparison '>' is not supported"),
    ("(and (clear ?y) (not", "(and (= (fuel) 1) (not", "d.pddl:7:24: numeric comparison '=' is not supported"),
])
def test_constructs_outside_the_fragment_are_refused(old, new, expected):
    text = DOMAIN.replace(old, new, 1)
    if "fuel" in new:  # one line more
        text = text.replace("(handempty))\n", "(handempty))\n  (:functions (fuel) - number)\n")
        expected = expected.replace("d.pddl:7:", "d.pddl:8:")
    message = domain_error(text, UnsupportedPDDLError)
    assert message.startswith(expected + " (supported: STRIPS, typing")


def test_derived_predicates_are_read_and_numeric_fluents_refused():
    derived = DOMAIN[:-2] + "\n  (:derived (handempty) (not (exists (?x - block) (on ?x ?x)))))\n"
    assert parse_domain(derived, "d.pddl").derived == {"handempty"}
    fluent = DOMAIN.replace("(handempty))\n", "(handempty))\n  (:functions (fuel) - number)\n").replace(
        "(not (clear ?y)))", "(not (clear ?y)) (decrease (fuel) 1))")
    assert domain_error(fluent, UnsupportedPDDLError).startswith("d.pddl:9:47: numeric effect 'decrease' is not supported")
    other = fluent.replace("(decrease (fuel) 1)", "(increase (fuel) 1)")
    assert domain_error(other, UnsupportedPDDLError).startswith(
        "d.pddl:9:56: numeric fluent 'fuel' (only (total-cost) may be increased) is not supported")

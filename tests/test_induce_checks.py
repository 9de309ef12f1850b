"""Domain induction's parts: the demonstrations format, replay rules, typing, behaviour
comparison and the prompts."""

from __future__ import annotations

import json

import pytest
from sct_induce.behaviour import compare_behaviour
from sct_induce.checks import DomainChecker, domain_text_of
from sct_induce.demos import InputError, load_input
from sct_induce.problems import Mismatch, build_problem
from sct_induce.prompts import FEEDBACK_TEMPLATE, feedback_prompt, generation_prompt

from sct_sdk.model import Atom, Task

from .test_induce import BLOCKS, SCT, SOURCE, variant

#: Gripper-style two-room domain: typed, one latent predicate (free) the observations lack.
ROOMS = """(define (domain rooms)
  (:requirements :strips :typing)
  (:types room ball)
  (:predicates (at ?b - ball ?r - room) (robot-at ?r - room) (carry ?b - ball) (free))
  (:action pick :parameters (?b - ball ?r - room)
     :precondition (and (at ?b ?r) (robot-at ?r) (free))
     :effect (and (carry ?b) (not (at ?b ?r)) (not (free))))
  (:action move :parameters (?from - room ?to - room)
     :precondition (robot-at ?from)
     :effect (and (robot-at ?to) (not (robot-at ?from)))))"""

ROOM_DEMO = {
    "name": "fetch",
    "objects": ["ball1", "left", "right"],
    "steps": [
        {"state": ["(at ball1 right)", "(robot-at left)"], "action": "(move left right)"},
        {"state": ["(at ball1 right)", "(robot-at right)"], "action": ["pick", "ball1", "right"]},
        {"state": [["carry", "ball1"], ["robot-at", "right"]]},
    ],
}


def checker(demo: dict) -> DomainChecker:
    return DomainChecker(SCT, load_input("", json.dumps(demo)))


# --- the demonstrations file ----------------------------------------------------------------


def test_a_single_demonstration_with_string_atoms_and_a_final_step_without_action():
    source = load_input("", json.dumps(ROOM_DEMO))
    (demo,) = source.demonstrations
    assert demo.actions[0].as_list() == ["move", "left", "right"] and len(demo.states) == 3
    # the atoms true at the end that were not at the start
    assert demo.goal == (Atom("carry", ("ball1",)), Atom("robot-at", ("right",)))
    assert source.vocabulary == {"at": 2, "robot-at": 1, "carry": 1}
    assert dict(demo.objects) == {"ball1": None, "left": None, "right": None}


@pytest.mark.parametrize("data, message", [
    ([{"steps": []}], "demonstrations[0].steps: expected a non-empty list of steps"),
    ([{"steps": [{"state": [], "action": ["a"]}]}],
     "demonstrations[0]: needs 'final_state' (the state after the last action) and at least one action"),
    ([{"steps": [{"state": [["on", "a"]], "action": ["x", "a"]}], "final_state": [["on", "a", "b"]]}],
     "demonstrations[0].final_state[0]: 'on' has 2 argument(s) here and 1 elsewhere"),
    ([{"objects": ["a"], "steps": [{"state": [["on", "a", "b"]], "action": ["x", "a"]}], "final_state": []}],
     "demonstrations[0].objects: objects used but not listed: b"),
    ({"demonstrations": [{"steps": [{"state": [42], "action": ["x"]}], "final_state": []}]},
     "demonstrations[0].steps[0].state[0]: expected [predicate, arg, ...] or '(p a b)', got 42"),
    ({"predicates": {"on": -1}}, "predicates.on: arity must be a non-negative integer, got -1"),
    ({}, "top level: no demonstrations, problems or description"),
    ({"demonstrations": [ROOM_DEMO, ROOM_DEMO]}, "names: demonstrations and problems need distinct names: fetch"),
])
def test_bad_demonstrations_say_where(data, message):
    with pytest.raises(InputError) as info:
        load_input("", json.dumps(data), "demos.json")
    assert str(info.value) == f"demos.json: {message}"
    assert info.value.exit_code == 2


def test_invalid_json_is_located():
    with pytest.raises(InputError, match=r"^demos.json:1:2: not valid JSON: "):
        load_input("", "{x", "demos.json")


def test_nothing_at_all_is_refused():
    with pytest.raises(InputError, match="nothing to induce a domain from"):
        load_input("  ")


# --- replay and typing ----------------------------------------------------------------------


def test_untyped_objects_take_the_types_the_demonstrated_actions_demand():
    domain = SCT.parse_domain(ROOMS)
    demo = load_input("", json.dumps(ROOM_DEMO)).demonstrations[0]
    problem = build_problem(domain, demo.as_problem(), demo.actions)
    assert dict(problem.objects) == {"ball1": "ball", "left": "room", "right": "room"}


def test_latent_predicates_start_false_so_the_domain_must_make_them_true():
    error = checker(ROOM_DEMO).replay(SCT.parse_domain(ROOMS), load_input("", json.dumps(ROOM_DEMO)).demonstrations[0])
    assert error.message == ("demonstration 'fetch' does not replay: step 2 of 2, (pick ball1 right): precondition "
                             "of (pick ball1 right) not satisfied: (free)\n"
                             "state before the step: (at ball1 right) (robot-at right)")


def test_a_latent_predicate_the_domain_maintains_itself_replays():
    # move sets (free), so pick finds it true
    text = ROOMS.replace("(robot-at ?to) (not (robot-at ?from))", "(robot-at ?to) (not (robot-at ?from)) (free)")
    domain = SCT.parse_domain(text)
    demo = load_input("", json.dumps(ROOM_DEMO)).demonstrations[0]
    assert checker(ROOM_DEMO).replay(domain, demo) is None


def test_a_declared_object_type_must_exist_in_a_typed_domain():
    demo = dict(ROOM_DEMO, objects={"ball1": "sphere", "left": "room", "right": "room"})
    source = load_input("", json.dumps(demo))
    with pytest.raises(Mismatch, match=r"^object 'ball1' has the type 'sphere', which the domain does not declare "
                                       r"\(declared types: ball, object, room\)$"):
        build_problem(SCT.parse_domain(ROOMS), source.demonstrations[0].as_problem())


def test_an_observed_predicate_with_another_arity_is_a_replay_error():
    domain = SCT.parse_domain(ROOMS.replace("(carry ?b - ball)", "(carry ?b - ball ?r - room)")
                              .replace("(carry ?b)", "(carry ?b ?r)"))
    demo = load_input("", json.dumps(ROOM_DEMO)).demonstrations[0]
    error = checker(ROOM_DEMO).replay(domain, demo)
    assert error.message == ("demonstration 'fetch': goal atom of 'fetch' (carry ball1) has 1 argument(s), "
                             "but the domain declares 'carry' with 2")


def test_unknown_demonstrated_action_is_named():
    demo = load_input("", json.dumps(ROOM_DEMO)).demonstrations[0]
    error = checker(ROOM_DEMO).replay(SCT.parse_domain(ROOMS.replace("(:action move", "(:action go")), demo)
    assert error.kind == "replay" and error.message.startswith("demonstration 'fetch' does not replay: step 1 of 2, "
                                                               "(move left right): ")
    assert "move" in error.message.split(": ", 2)[2]


# --- behaviour comparison -------------------------------------------------------------------


def _task(text: str):
    domain = SCT.parse_domain(text)
    return Task(domain, build_problem(domain, SOURCE.demonstrations[0].as_problem()))


def test_identical_domains_behave_alike_on_the_whole_reachable_space():
    result = compare_behaviour(_task(BLOCKS), _task(BLOCKS))
    assert result.same and result.complete and result.states == 22


def test_a_dropped_precondition_that_matters_is_found():
    looser = variant("(top ?b) (hand_free ?r))", "(hand_free ?r))")  # pick-up without (top ?b)
    result = compare_behaviour(_task(BLOCKS), _task(looser))
    assert not result.same
    assert result.difference.startswith("allows [(holding ")


def test_the_comparison_stops_at_the_state_bound():
    result = compare_behaviour(_task(BLOCKS), _task(BLOCKS), max_states=5)
    assert result.same and not result.complete and result.states == 5


# --- prompts ----------------------------------------------------------------------------------


def test_the_feedback_prompt_is_the_papers_box():
    assert FEEDBACK_TEMPLATE.template == (
        "### **Role** ###\n"
        "You are an expert in AI Planning (PDDL) and robotics task modeling. Your task is to fix mistakes of a PDDL "
        "planning domain.\n\n"
        "### **PDDL Domain** ###\nThe current domain is:$domain\n\n"
        "### **Problem** ###\nThe planning problem is: $problem\n\n"
        "### **Error** ###\nAn error occurred during solving planning problem, the returned error is:$error")
    text = feedback_prompt("(define (domain d))", "(define (problem p))", "boom")
    assert "The current domain is:(define (domain d))" in text
    assert "the returned error is:boom\n\n### **Output**" in text


def test_the_generation_prompt_shows_vocabulary_objects_and_demonstrations():
    text = generation_prompt(load_input("Fetch the ball.", json.dumps(ROOM_DEMO)))
    assert "### **Task Description** ###\nFetch the ball.\n\n" in text
    assert "name/arity: at/2, carry/1, robot-at/1" in text
    assert "### **Objects** ###\nball1, left, right\n\n" in text
    assert ("### **Demonstration fetch** ###\nState 0: [[at, ball1, right], [robot-at, left]]\n"
            "Action 1: [move, left, right]\n") in text
    assert "State 2: [[carry, ball1], [robot-at, right]]" in text


def test_the_domain_is_taken_from_the_last_define_in_a_reply():
    reply = "Draft: (define (domain a))\nFinal:\n```pddl\n(define (domain b))\n```"
    assert domain_text_of(reply) == "(define (domain b))\n```"
    assert domain_text_of("no domain here") == "no domain here"

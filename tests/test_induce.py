"""Domain induction: the generate-check-repair loop and pruning, driven by scripted model replies.

Demonstrations are recorded from the built-in Blocksworld (the paper's predicate vocabulary);
the scripted model answers with that domain, or with a broken variant first and the domain
after the feedback prompt.
"""

from __future__ import annotations

import json

import pytest

from sct_induce import InductionFailed, InductionOptions, induce, load_input
from sct_induce.checks import NO_PROBLEM, CheckOptions, domain_text_of
from sct_induce.demos import record_demonstration
from sct_induce.prompts import FEEDBACK_OUTPUT, feedback_prompt, generation_prompt
from sct_sdk import Sct
from sct_sdk.model import Atom, Plan, Problem, Task
from sct_suites.catalog import domain_text

BLOCKS = domain_text("blocksworld.pddl")
SCT = Sct()
TRUTH = SCT.parse_domain(BLOCKS, "blocksworld.pddl")

#: The paper's appendix example of an LLM-generated domain (verbatim).
PAPER_DOMAIN = """(define (domain LLM_generated_domain)
    (:requirements :strips :equality)
    (:predicates
        (obj ?b1)
        (on-table ?b1 ?t1)
        (holding ?b1 ?r1)
        (hand_free ?r1)
        (top ?b2)
        (above ?b1 ?b2)
        (robot ?r1)
        (table ?t1)
        (aligned ?b1 ?b2)
    )

    (:action pick-up
        :parameters (?b1 ?t1 ?r1)
        :precondition (and (obj ?b1) (robot ?r1)(on-table ?b1 ?t1) (top ?b1) (hand_free ?r1) (table ?t1))
        :effect (and (not (hand_free ?r1)) (not (on-table ?b1 ?t1)) (holding ?b1 ?r1))
    )

    (:action stack
        :parameters (?b1 ?b2 ?r1)
        :precondition (and (obj ?b1)(top ?b1) (holding ?b1 ?r1) (robot ?r1)(top ?b2) (obj ?b2))
        :effect (and (above ?b1 ?b2) (hand_free ?r1) (not (top ?b2)) (not (holding ?b1 ?r1)))
    )

    (:action unstack
        :parameters (?b1 ?b2 ?r1)
        :precondition (and (obj ?b1) (robot ?r1)(top ?b1) (above ?b1 ?b2) (hand_free ?r1)(obj ?b2))
        :effect (and (not (hand_free ?r1)) (not (above ?b1 ?b2)) (top ?b2) (holding ?b1 ?r1))
    )

    (:action put-down
        :parameters (?b1 ?t1 ?r1)
        :precondition (and (obj ?b1)(holding ?b1 ?r1) (top ?b1) (robot ?r1) (table ?t1))
        :effect (and (hand_free ?r1) (not (holding ?b1 ?r1)) (on-table ?b1 ?t1))
    )

    (:action rotate
        :parameters (?b1 ?b2 ?t1 ?r1)
        :precondition (and (table ?t1) (robot ?r1) (obj ?b2) (obj ?b1) (on-table ?b2 ?t1) (holding ?b1 ?r1))
        :effect (and (aligned ?b1 ?b2))
    )
)"""


def _state(*atoms: tuple) -> frozenset:
    return frozenset(Atom(a[0], tuple(a[1:])) for a in atoms)


_BASE = (("obj", "a"), ("obj", "b"), ("obj", "c"), ("robot", "r"), ("table", "t"), ("hand_free", "r"))
ALL_ON_TABLE = _state(*_BASE, *(("on-table", x, "t") for x in "abc"), *(("top", x) for x in "abc"))
A_ON_B = _state(*_BASE, ("above", "a", "b"), ("on-table", "b", "t"), ("on-table", "c", "t"), ("top", "a"), ("top", "c"))
OBJECTS = {x: "object" for x in "abctr"}


def demonstrations(typed: bool = False) -> dict:
    """Two demonstrations covering all four actions, and one extra problem (a 3-tower) whose
    second stack goes onto a block that is not on the table, which no demonstration shows."""
    def record(init, plan, name):
        task = Task(TRUTH, Problem(name, "blocksworld", OBJECTS, init))
        return record_demonstration(SCT, task, Plan.of(plan), name, typed=typed)

    return {
        "description": "Blocks on a table and one robot arm that picks, places and stacks them.",
        "demonstrations": [
            record(ALL_ON_TABLE, [("pick-up", "a", "t", "r"), ("stack", "a", "b", "r")], "demo-1"),
            record(A_ON_B, [("unstack", "a", "b", "r"), ("put-down", "a", "t", "r"),
                            ("pick-up", "b", "t", "r"), ("stack", "b", "c", "r")], "demo-2"),
        ],
        "problems": [{"name": "tower", "objects": sorted(OBJECTS),
                      "init": [[a.predicate, *a.args] for a in sorted(ALL_ON_TABLE)],
                      "goal": [["above", "a", "b"], ["above", "b", "c"]]}],
    }


SOURCE = load_input("", json.dumps(demonstrations()))


def variant(old: str, new: str, text: str = BLOCKS) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


#: A ")" missing at the end of put-down's effect.
SYNTAX_ERROR = variant("(not (holding ?b ?r))))", "(not (holding ?b ?r)))")
#: stack forgets that the block below is no longer top.
NO_TOP_DELETE = variant("(not (holding ?b1 ?r)) (not (top ?b2))))", "(not (holding ?b1 ?r))))")
#: put-down forgets that the hand is free afterwards.
NO_HAND_FREE = variant("(on-table ?b ?t) (hand_free ?r) (not (holding ?b ?r))",
                       "(on-table ?b ?t) (not (holding ?b ?r))")
#: stack only onto a block on the table t: replays both demonstrations, cannot build a 3-tower.
TABLE_ONLY = variant("(holding ?b1 ?r) (top ?b2) (not (= ?b1 ?b2)))",
                     "(holding ?b1 ?r) (top ?b2) (on-table ?b2 t) (not (= ?b1 ?b2)))",
                     variant("(:predicates", "(:constants t)\n  (:predicates"))
#: renames 'above' to 'over': the demonstrated tasks and the tower cannot be stated.
NO_ABOVE = BLOCKS.replace("(above ", "(over ")


def fenced(text: str) -> str:
    """A reply as chat models write it: prose, then the domain in a fenced block."""
    return f"Predicates: on-table, holding, ...\nActions: pick-up, put-down, stack, unstack.\n\n```pddl\n{text}\n```\n"


class ScriptedModel:
    """A LanguageModel whose replies are fixed in the test; it records every prompt."""

    def __init__(self, *replies: str, name: str = "scripted"):
        self.name = name
        self.replies = list(replies)
        self.prompts: list[str] = []

    def chat(self, messages, **options):
        assert [m["role"] for m in messages] == ["user"]
        self.prompts.append(messages[0]["content"])
        assert self.replies, "the loop asked for more replies than the test scripted"
        return {"choices": [{"message": {"role": "assistant", "content": self.replies.pop(0)}}]}


def run(*replies: str, max_repairs: int = 3, prune: bool = True, source=SOURCE):
    model = ScriptedModel(*replies)
    return model, induce(SCT, model, source, InductionOptions(max_repairs=max_repairs, prune=prune))


# --- the loop ---------------------------------------------------------------------------------


def test_correct_domain_passes_at_once_and_is_pruned_of_what_nothing_needs():
    model, result = run(fenced(BLOCKS))
    assert result.status == "success" and len(result.iterations) == 1
    assert model.prompts == [generation_prompt(SOURCE)]
    assert result.iterations[0].errors == () and result.iterations[0].prompt_kind == "generate"
    removed = [(r["kind"], r["action"], r["literal"]) for r in result.pruning.removals]
    # obj and robot hold of exactly the objects the other preconditions already pin down;
    # table ?t is implied in pick-up by on-table ?b ?t, but not in put-down (?t is free there).
    assert removed == [("predicate", None, "obj"), ("predicate", None, "robot"),
                       ("precondition", "pick-up", "(table ?t)")]
    assert list(result.domain.predicates) == ["table", "on-table", "holding", "hand_free", "top", "above"]
    put_down = result.domain.actions["put-down"].precondition.positive
    assert put_down == (Atom("table", ("?t",)), Atom("holding", ("?b", "?r")))
    assert result.message == ("the domain of iteration 0 passes every check "
                              "(0 repair(s), pruning removed 3 component(s))")


def test_syntax_error_is_fed_back_with_its_location_and_repaired():
    model, result = run(fenced(SYNTAX_ERROR), BLOCKS, prune=False)
    assert result.status == "success" and len(result.iterations) == 2
    first, second = result.iterations
    assert [e.kind for e in first.errors] == ["parse"]
    # the line is counted in the domain text shown to the model (from its "(define" on)
    assert first.errors[0].message == ("iteration-0.pddl:12:3: unbalanced parentheses: this '(' is probably never "
                                       "closed (1 still open at the end of the file)")
    assert second.prompt_kind == "repair" and second.repairs == first.errors[0]
    expected = feedback_prompt(domain_text_of(fenced(SYNTAX_ERROR)), NO_PROBLEM, first.errors[0].message)
    assert model.prompts[1] == expected


def test_missing_delete_effect_fails_replay_with_the_state_difference_then_is_repaired():
    model, result = run(NO_TOP_DELETE, BLOCKS, prune=False)
    assert result.status == "success"
    error = result.iterations[0].errors[0]
    assert error.kind == "replay" and error.problem == "demo-1"
    assert error.message == ("demonstration 'demo-1' does not replay: after step 2 of 2, (stack a b r), "
                             "the domain makes true (top b), which is not observed")
    prompt = model.prompts[1]
    assert "The current domain is:" + domain_text_of(NO_TOP_DELETE) + "\n\n### **Problem** ###" in prompt
    assert "Demonstrated plan:\n(pick-up a t r)\n(stack a b r)" in prompt
    assert prompt.endswith("the returned error is:" + error.message + FEEDBACK_OUTPUT)


def test_missing_add_effect_fails_a_later_precondition_then_is_repaired():
    _, result = run(NO_HAND_FREE, BLOCKS, prune=False)
    errors = result.iterations[0].errors
    assert [(e.kind, e.problem) for e in errors] == [("replay", "demo-2")]
    assert errors[0].message.startswith(
        "demonstration 'demo-2' does not replay: after step 2 of 4, (put-down a t r), "
        "the domain misses the observed (hand_free r)")
    assert result.status == "success" and len(result.iterations) == 2


def test_domain_that_replays_but_cannot_solve_a_problem_is_repaired():
    model, result = run(TABLE_ONLY, BLOCKS, prune=False)
    errors = result.iterations[0].errors
    assert [(e.kind, e.problem) for e in errors] == [("solve", "tower")]
    assert errors[0].message.startswith("problem 'tower': the planner 'gbfs' found no plan (status unsolvable")
    assert "(:goal (and (above a b)" in model.prompts[1]
    assert result.status == "success" and len(result.iterations) == 2


def test_domain_without_an_observed_goal_predicate_cannot_state_the_problems():
    _, result = run(NO_ABOVE, BLOCKS, prune=False)
    errors = result.iterations[0].errors
    assert [(e.kind, e.problem) for e in errors] == [("replay", "demo-1"), ("replay", "demo-2"), ("solve", "tower")]
    assert errors[2].message == ("problem 'tower': goal atom (above a b) of 'tower' uses the predicate 'above', "
                                 "which the domain does not declare")


def test_gives_up_at_the_bound_with_every_iteration_recorded():
    model, result = run(SYNTAX_ERROR, SYNTAX_ERROR, SYNTAX_ERROR, max_repairs=2)
    assert result.status == "gave-up" and not result.success and result.domain is None
    assert len(model.prompts) == 3 and [it.prompt_kind for it in result.iterations] == ["generate", "repair", "repair"]
    assert result.message.startswith("gave up after 2 repair(s): the domain of iteration 2 still fails 1 check(s); "
                                     "the first: [parse] iteration-2.pddl:")
    report = result.to_dict()
    assert report["status"] == "gave-up" and report["pruning"] is None and report["repairs"] == 2
    assert [it["errors"][0]["kind"] for it in report["iterations"]] == ["parse"] * 3


def test_zero_repairs_means_one_attempt():
    model, result = run(SYNTAX_ERROR, max_repairs=0)
    assert result.status == "gave-up" and len(model.prompts) == 1


def test_pruning_the_papers_example_domain():
    _, result = run(PAPER_DOMAIN)
    assert result.status == "success"
    removed = [(r["kind"], r["action"], r["literal"]) for r in result.pruning.removals]
    assert removed == [
        ("predicate", None, "obj"), ("predicate", None, "robot"),
        ("predicate", None, "aligned"),  # never observed, never needed
        ("action", None, "rotate"),  # with aligned gone it changes nothing
        ("precondition", "pick-up", "(table ?t1)"),
        ("precondition", "stack", "(top ?b1)"),  # a held block stays top in this vocabulary
        ("precondition", "put-down", "(top ?b1)"),
    ]
    assert sorted(result.domain.actions) == ["pick-up", "put-down", "stack", "unstack"]
    # with 'aligned' (9 atoms over 3 blocks) more than 2000 states are reachable: those
    # comparisons were partial, so the planner checked the problems too
    assert result.pruning.passes == 2 and result.pruning.partial == ["demo-1", "demo-2", "tower"]
    # every rejection says why: here, each one changes what the domain allows somewhere
    reasons = {r["reason"].split(":")[0] for r in result.pruning.rejected}
    assert all(r.startswith(("changes the behaviour on", "demonstration")) for r in reasons), reasons
    # the pruned domain is still a correct model of the demonstrations
    assert SCT.parse_domain(result.domain_text, "pruned.pddl") == result.domain


def test_removing_a_precondition_that_matters_is_rejected_with_the_new_behaviour():
    _, result = run(BLOCKS)
    hand = next(r for r in result.pruning.rejected if r["action"] == "pick-up" and r["literal"] == "(hand_free ?r)")
    assert hand["reason"].startswith("changes the behaviour on 'demo-1': allows [(holding ")


def test_without_problems_pruning_is_skipped():
    source = load_input("Blocks on a table.")
    model, result = run(BLOCKS, source=source)
    assert result.status == "success" and result.pruning.skipped.startswith("no demonstrations or problems")
    assert "Infer the task" not in model.prompts[0] and "Blocks on a table." in model.prompts[0]


def test_random_walk_samples_join_the_checks_and_the_pruning():
    model = ScriptedModel(BLOCKS)
    check = CheckOptions(sampler="random-walk", samples=3, sampler_options={"max_length": 6})
    result = induce(SCT, model, SOURCE, InductionOptions(check=check))
    assert result.status == "success"
    assert result.pruning.problems == ["demo-1", "demo-2", "tower", "sampled-1", "sampled-2", "sampled-3"]
    assert [r["literal"] for r in result.pruning.removals] == ["obj", "robot", "(table ?t)"]


def test_a_failing_sampler_is_a_check_error():
    check = CheckOptions(sampler="random-walk", samples=1, sampler_options={"min_length": 5, "max_length": 2})
    result = induce(SCT, ScriptedModel(BLOCKS), SOURCE, InductionOptions(max_repairs=0, check=check))
    assert result.status == "gave-up"
    (error,) = result.iterations[0].errors
    assert error.kind == "sample" and error.message.startswith("the problem sampler 'random-walk' failed: ")


def test_an_empty_reply_is_a_parse_error_that_says_so():
    _, result = run("", BLOCKS, prune=False)
    assert result.iterations[0].errors[0].message == (
        "iteration-0.pddl:1:1: the reply is empty: it holds no (define (domain ...) ...) form")
    assert result.status == "success"


def test_the_induced_domain_source_returns_the_pruned_domain_or_raises_with_the_report():
    source = SCT.domain_sources.get("induced")
    domain = source.load_domain(model=ScriptedModel(SYNTAX_ERROR, BLOCKS), demonstrations=json.dumps(demonstrations()))
    assert list(domain.predicates) == ["table", "on-table", "holding", "hand_free", "top", "above"]
    with pytest.raises(InductionFailed) as info:
        source.load_domain(model=ScriptedModel(SYNTAX_ERROR), description="Blocks.",
                           options=InductionOptions(max_repairs=0))
    assert info.value.exit_code == 1 and info.value.result.status == "gave-up"
    assert str(info.value).startswith("gave up after 0 repair(s)")


#: The Blocksworld with typed parameters: the types do the obj/table/robot predicates' job.
TYPED = (variant("(:requirements :strips :equality)",
                 "(:requirements :strips :typing :equality)\n  (:types block table robot)")
         .replace(":parameters (?b ?t ?r)", ":parameters (?b - block ?t - table ?r - robot)")
         .replace(":parameters (?b1 ?b2 ?r)", ":parameters (?b1 ?b2 - block ?r - robot)"))


@pytest.mark.parametrize("typed_objects", [True, False])
def test_a_typed_domain_replays_typed_or_untyped_demonstrations_and_types_make_predicates_redundant(typed_objects):
    data = demonstrations()
    if typed_objects:
        types = {"a": "block", "b": "block", "c": "block", "t": "table", "r": "robot"}
        for holder in (*data["demonstrations"], *data["problems"]):
            holder["objects"] = types
    _, result = run(TYPED, source=load_input("", json.dumps(data)))
    assert result.status == "success" and result.iterations[0].errors == ()
    # untyped objects take their types from the demonstrated actions, in the tower problem too
    assert [r["literal"] for r in result.pruning.removals] == ["obj", "robot", "table"]
    assert result.domain.actions["put-down"].precondition.positive == (Atom("holding", ("?b", "?r")),)

"""Scoring one completion, the methods' prompts and vote, and the summary arithmetic."""

from __future__ import annotations

import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sct_sdk import Plan, Sct, Task
from sct_sdk.listformat import format_plan
from sct_sdk.prompts import evaluation_messages

from sct_eval import COT_INSTRUCTION, Method, score_completion
from sct_eval.methods import most_common_category, plan_key, vote
from sct_eval.summary import csv_rows, stats, summarize


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


@pytest.fixture(scope="module")
def bw(sct):
    """bw-classic task 0: a 6-step stack task, and its certified optimal plan."""
    from sct_suites import get_suite

    st = get_suite("bw-classic").task(0)
    domain = sct.domain_sources.get("blocksworld").load_domain()
    return Task(domain, st.task.problem), st.task.plan


def test_the_optimal_plan_succeeds_in_every_accepted_syntax(sct, bw):
    task, plan = bw
    as_list = format_plan(plan)
    as_ints = re.sub(r"\b[a-z](\d+)\b", r"\1", as_list)  # the paper's [[pick-up, 4, 1, 0], ...]
    assert as_ints.startswith("[[pick-up, 4, 1, 0]")
    as_ipc = "\n" + "".join(f"{s}\n" for s in plan)
    for inner in (as_list, as_ints, as_ipc, as_list.upper()):
        verdict = score_completion(sct, f"thinking...\n<FINAL>{inner}</FINAL>\n", task)
        assert verdict.success and verdict.category is None, inner
        assert verdict.progress_score == 1.0 and verdict.plan == plan


def test_the_last_final_counts_and_nested_openings_are_skipped(sct, bw):
    task, plan = bw
    wrong = Plan(plan.steps[:2])
    assert score_completion(sct, f"<FINAL>{format_plan(plan)}</FINAL> no: <FINAL>{format_plan(wrong)}</FINAL>",
                            task).category == "goal-not-reached"
    verdict = score_completion(sct, f"<FINAL>draft <FINAL>{format_plan(plan)}</FINAL>", task)
    assert verdict.success and verdict.final == format_plan(plan)


@pytest.mark.parametrize("text, category, detail", [
    ("no tags at all", "no-final", "the completion holds no <FINAL>...</FINAL>"),
    ("<FINAL>[[pick-up, b4, t1, r0]]", "no-final", "the completion holds no <FINAL>...</FINAL>"),
    ("<FINAL>first pick up b4</FINAL>", "unparsable", "line 1: expected one '(action arg ...)', found 'first pick up b4'"),
    ("<FINAL>[[pick-up, b4, t1, r0]</FINAL>", "unparsable", "line 1: the list is not closed (missing ']')"),
])
def test_completions_without_a_plan(sct, bw, text, category, detail):
    task, _ = bw
    verdict = score_completion(sct, text, task)
    assert (verdict.success, verdict.category, verdict.detail) == (False, category, detail)
    assert verdict.progress_score == 0.0 and verdict.goal_fraction == 0.0 and verdict.plan is None


def test_an_invalid_step_and_a_short_plan(sct, bw):
    task, plan = bw
    unknown = score_completion(sct, "<FINAL>[[pick-up, 99, 1, 0]]</FINAL>", task)  # as 'b99' would be
    assert (unknown.category, unknown.first_failure["kind"]) == ("invalid-step", "unknown-object")
    verdict = score_completion(sct, f"<FINAL>{format_plan(Plan((plan[0], *plan.steps)))}</FINAL>", task)
    assert verdict.category == "invalid-step"
    assert verdict.first_failure["index"] == 1 and verdict.first_failure["kind"] == "unsatisfied-precondition"
    assert verdict.detail.startswith("step 2 (pick-up b4 t1 r0): ")
    # progress is measured in the state before the failing step: after (pick-up b4 t1 r0)
    expected = sct.validate(task, Plan(plan.steps[:1])).progress_score
    assert verdict.progress_score == expected and 0 < expected < 1

    verdict = score_completion(sct, f"<FINAL>{format_plan(Plan(plan.steps[:-1]))}</FINAL>", task)
    assert verdict.category == "goal-not-reached" and verdict.first_failure is None
    assert verdict.detail == "goal literals not reached: (above b5 b2) (hand_free r0)"  # a held block stays top

    verdict = score_completion(sct, "<FINAL>[]</FINAL>", task)
    assert verdict.category == "goal-not-reached" and verdict.plan == Plan(())


def test_direct_uses_the_papers_prompt_and_prompt_cot_appends_its_instruction(bw):
    task, _ = bw
    paper = evaluation_messages(task)
    assert Method("direct").messages(task) == paper
    cot = Method("prompt-cot").messages(task)
    assert cot[0] == paper[0]
    assert cot[1]["content"] == paper[1]["content"] + "\n\n" + COT_INSTRUCTION
    assert Method("majority-vote", 3).messages(task) == paper


def test_method_arguments_are_checked():
    assert Method.of("direct", 5).k == 1 and Method.of("majority-vote", 5).label == "majority-vote@5"
    for bad, message in ((lambda: Method("beam"), "unknown method 'beam'"),
                         (lambda: Method("direct", 3), "method 'direct' takes one sample"),
                         (lambda: Method("majority-vote", 0), "--k must be at least 1")):
        with pytest.raises(Exception, match=message):
            bad()


def test_the_vote_compares_normalised_plans_and_breaks_ties_by_first_sample(sct, bw):
    task, plan = bw
    other = Plan(plan.steps[:-1])
    as_ints = sct.parse_plan(re.sub(r"\b[a-z](\d+)\b", r"\1", format_plan(plan)), task)
    assert plan_key(as_ints) == plan_key(plan)
    assert vote([None, other, plan, as_ints]) == 2  # plan: 2 votes (one written with integers)
    assert vote([other, plan, plan, other]) == 0  # 2-2 tie: the plan sampled first
    assert vote([None, plan, other, None]) == 1
    assert vote([None, None]) is None
    assert most_common_category(["no-final", "unparsable", "unparsable", "no-final"]) == 0
    assert most_common_category(["model-error", "no-final", "no-final"]) == 1


def _record(suite, bucket, success, progress, tokens, category, model="m", method="direct"):
    return {"model": model, "method_label": method, "suite": suite, "bucket": bucket, "success": success,
            "progress_score": progress, "completion_tokens": tokens, "category": category, "detail": category}


def test_summary_pools_tasks_for_overall_and_counts_categories():
    records = [
        _record("bw-classic", "0-10", True, 1.0, 100, None),
        _record("bw-classic", "10-20", False, 0.5, 300, "invalid-step"),
        _record("bw-align", "30+", False, 0.0, None, "model-error"),
        _record("bw-align", "30+", True, 1.0, 200, None),
        _record("bw-align", "0-10", False, 0.25, 50, "no-final"),
        _record("bw-align", "0-10", True, 1.0, 10, None, model="other"),
    ]
    summary = summarize(records, [("m", "m", "direct")], ["bw-classic", "bw-align"])
    run = summary["runs"][0]
    assert run["suites"]["bw-classic"]["success_rate"] == 0.5
    assert run["suites"]["bw-align"]["success_rate"] == pytest.approx(1 / 3)
    overall = run["overall"]
    assert (overall["n"], overall["successes"], overall["success_rate"]) == (5, 2, 0.4)
    assert overall["progress_score"] == pytest.approx((1 + 0.5 + 0 + 1 + 0.25) / 5)
    assert overall["mean_completion_tokens"] == pytest.approx((100 + 300 + 200 + 50) / 4)
    assert overall["failures"] == {"no-final": 1, "unparsable": 0, "invalid-step": 1, "goal-not-reached": 0,
                                   "model-error": 1}
    assert list(overall["buckets"]) == ["0-10", "10-20", "30+"]
    assert overall["buckets"]["30+"] == {"n": 2, "successes": 1, "success_rate": 0.5, "progress_score": 0.5}
    assert run["model_errors"] == ["model-error"]
    rows = csv_rows(summary)
    assert [(r["suite"], r["bucket"]) for r in rows] == [
        ("bw-classic", "all"), ("bw-classic", "0-10"), ("bw-classic", "10-20"),
        ("bw-align", "all"), ("bw-align", "0-10"), ("bw-align", "30+"),
        ("overall", "all"), ("overall", "0-10"), ("overall", "10-20"), ("overall", "30+")]
    assert stats([]) ["success_rate"] == 0.0 and stats([])["mean_completion_tokens"] is None


_PLAN_ALPHABET = "[](),;:'\" \n\t-_?=0123456789abrt" + "pick-up stack unstack put-down b2 b3 t1 r0 <FINAL></FINAL>"


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.text(alphabet=st.sampled_from(sorted(set(_PLAN_ALPHABET))), max_size=80) |
       st.lists(st.lists(st.sampled_from(["pick-up", "stack", "b2", "b3", "b9", "t1", "r0", "2", "0", "1", "x", ""]),
                         max_size=4), max_size=5).map(lambda steps: "[" + ", ".join(
                             "[" + ", ".join(s) + "]" for s in steps) + "]"))
def test_any_text_inside_final_gets_a_verdict(sct, bw, inner):
    task, _ = bw
    verdict = score_completion(sct, f"<FINAL>{inner}</FINAL>", task)
    assert verdict.category in (None, "no-final", "unparsable", "invalid-step", "goal-not-reached")
    assert 0.0 <= verdict.progress_score <= 1.0
    assert (verdict.plan is None) == (verdict.category in ("no-final", "unparsable"))

"""``sct_eval.evaluate`` with scripted models: verdicts, failures, voting, resume, outputs."""

from __future__ import annotations

import csv
import json
import threading
import time
from pathlib import Path

import pytest
from rich.console import Console

from sct_sdk import Plan, Sct, SctError, UnknownComponentError, create_plugin_manager, hookimpl

from sct_eval import EvalOptions, Method, evaluate
from sct_eval.table import comparison_table, failure_table

from .test_eval_models import EXPECTED_MIXED, Oracle, ScriptedModel, final, ipc, mixed, scripted_sct

SUITES = {"bw-classic": 6, "machine-parts-assembly": 6}


@pytest.fixture(scope="module")
def oracle() -> Oracle:
    return Oracle(Sct(), SUITES)


def test_each_task_gets_its_category_and_the_outputs_are_written(oracle, tmp_path: Path):
    model = ScriptedModel("mixed", oracle, mixed)
    result = evaluate(scripted_sct(model), ["mixed"], list(SUITES), [Method("direct")], tmp_path, n=6)
    assert len(result.records) == 12 and result.ran == 12
    for record in result.records:
        assert record["category"] == EXPECTED_MIXED[record["index"] % 6], record["id"]
        assert record["success"] == (record["category"] is None)
    assert all(o == {"max_tokens": 16384, "temperature": 0.0} for o in model.options)
    first = result.records[0]
    assert first["id"] == "mixed|direct|bw-classic|bw-classic-0000"
    assert (first["suite"], first["bucket"], first["optimal_length"], first["settings"]) == (
        "bw-classic", "0-10", 6, {"max_tokens": 16384, "temperature": 0.0})
    assert first["plan"] == "[[pick-up, b4, t1, r0], [stack, b4, b3, r0], [pick-up, b2, t1, r0], " \
                            "[stack, b2, b4, r0], [pick-up, b5, t1, r0], [stack, b5, b2, r0]]"
    assert first["completion"].startswith("Here is the plan. <FINAL>")
    assert first["completion_tokens"] == len(first["completion"].split()) == 28

    run = result.summary["runs"][0]
    for suite in SUITES:
        assert run["suites"][suite]["success_rate"] == pytest.approx(2 / 6)
        assert run["suites"][suite]["failures"] == {"no-final": 1, "unparsable": 1, "invalid-step": 1,
                                                    "goal-not-reached": 1, "model-error": 0}
    tokens = [r["completion_tokens"] for r in result.records]
    assert run["overall"]["mean_completion_tokens"] == pytest.approx(sum(tokens) / 12)
    progress = [r["progress_score"] for r in result.records]
    assert run["overall"]["progress_score"] == pytest.approx(sum(progress) / 12)

    assert json.loads((tmp_path / "summary.json").read_text()) == result.summary
    rows = list(csv.DictReader((tmp_path / "summary.csv").open()))
    overall = next(r for r in rows if r["suite"] == "overall" and r["bucket"] == "all")
    assert (overall["n"], overall["successes"], overall["no-final"]) == ("12", "4", "2")
    for png in ("success_by_bucket.png", "success_vs_tokens.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = (tmp_path / "results.jsonl").read_text().splitlines()
    assert sorted(json.loads(line)["id"] for line in lines) == sorted(r["id"] for r in result.records)


def test_errors_hangs_and_garbage_are_failures_and_the_run_completes(oracle, tmp_path: Path):
    def answer(info, sample):
        return [RuntimeError("connection reset"), "hang", {"unexpected": True}, final(info.plan)][info.index % 4]

    def slow_answer(info, sample):
        out = answer(info, sample)
        if out == "hang":
            time.sleep(3)
            return final(info.plan)
        return out

    model = ScriptedModel("flaky", oracle, slow_answer)
    started = time.perf_counter()
    result = evaluate(scripted_sct(model), ["flaky"], ["bw-classic"], [Method("direct")], tmp_path, n=4,
                      options=EvalOptions(timeout=0.3), plots=False)
    assert time.perf_counter() - started < 2.5
    got = {r["index"]: (r["category"], r["detail"]) for r in result.records}
    assert got == {
        0: ("model-error", "RuntimeError: connection reset"),
        1: ("model-error", "timeout: no reply within 0.3 s"),
        2: ("model-error", "malformed response (no choices): \"{'unexpected': True}\""),
        3: (None, None),
    }
    run = result.summary["runs"][0]
    assert run["overall"]["failures"]["model-error"] == 3 and run["overall"]["success_rate"] == 0.25
    assert run["model_errors"][0] == "RuntimeError: connection reset"
    assert not (tmp_path / "success_by_bucket.png").exists()


def test_majority_vote_picks_the_most_frequent_plan(oracle, tmp_path: Path):
    def answer(info, sample):
        short = final(Plan(info.plan.steps[:-1]))
        if info.index == 0:  # optimal plan twice (list and IPC syntax) beats every other answer
            return [short, final(info.plan), ipc(info.plan), "no plan", "<FINAL>??</FINAL>"][sample]
        if info.index == 1:  # 1-1 tie: the plan sampled first wins
            return [short, final(info.plan), "no plan", "no plan", "no plan"][sample]
        return ["no plan", "<FINAL>??</FINAL>", "<FINAL>??</FINAL>", "no plan", "nothing"][sample]  # no plan at all

    model = ScriptedModel("voter", oracle, answer)
    result = evaluate(scripted_sct(model), ["voter"], ["bw-classic"], [Method("majority-vote", 5)], tmp_path, n=3,
                      plots=False)
    assert all(o["temperature"] == 0.7 for o in model.options) and len(model.options) == 15
    by_index = {r["index"]: r for r in result.records}
    win = by_index[0]
    assert win["success"] and win["votes"] == 2 and win["completion"] == final(oracle_plan(oracle, 0))
    assert [s["category"] for s in win["samples"]] == ["goal-not-reached", None, None, "no-final", "unparsable"]
    assert win["completion_tokens"] == sum(s["completion_tokens"] for s in win["samples"])
    assert win["id"] == "voter|majority-vote@5|bw-classic|bw-classic-0000" and win["k"] == 5
    assert (by_index[1]["category"], by_index[1]["votes"]) == ("goal-not-reached", 1)
    assert (by_index[2]["category"], by_index[2]["votes"], by_index[2]["completion"]) == ("no-final", 0, "no plan")
    assert result.summary["runs"][0]["label"] == "voter (majority-vote@5)"


def oracle_plan(oracle: Oracle, index: int) -> Plan:
    return next(i.plan for i in oracle.by_problem.values() if i.suite == "bw-classic" and i.index == index)


class EventLog:
    """An ``sct_on_event`` listener that keeps every event."""

    def __init__(self):
        self.events = []

    @hookimpl
    def sct_on_event(self, event):
        self.events.append((event.kind, event.stage, event.current, event.total))


def test_progress_is_one_event_task_per_run_counting_resumed_records(oracle, tmp_path: Path):
    sct = scripted_sct(ScriptedModel("m", oracle, mixed))
    evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=2, plots=False)
    log = EventLog()
    sct.pm.register(log)
    evaluate(sct, ["m"], ["bw-classic"], [Method("direct"), Method("prompt-cot")], tmp_path, n=3, plots=False)
    assert log.events == [
        ("start", "m", None, 3), ("advance", "m", 2, 3), ("advance", "m", 3, 3), ("finish", "m", None, None),
        ("start", "m (prompt-cot)", None, 3), *[("advance", "m (prompt-cot)", i, 3) for i in range(4)],
        ("finish", "m (prompt-cot)", None, None),
    ]


def test_a_rerun_resumes_and_refuses_other_settings(oracle, tmp_path: Path):
    model = ScriptedModel("m", oracle, mixed)
    sct = scripted_sct(model)
    evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=3, plots=False)
    assert len(model.options) == 3
    result = evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=6, plots=False)
    assert len(model.options) == 6 and result.ran == 3 and len(result.records) == 6
    again = evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=6, plots=False)
    assert len(model.options) == 6 and again.ran == 0 and again.summary == result.summary
    lines = (tmp_path / "results.jsonl").read_text().splitlines()
    assert len(lines) == 6 and len({json.loads(line)["id"] for line in lines}) == 6

    with pytest.raises(SctError, match=r"holds m\|direct\|bw-classic\|bw-classic-0000 run with settings "
                                       r"\{'max_tokens': 16384, 'temperature': 0.0\}, not \{'max_tokens': 99"):
        evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=6, options=EvalOptions(max_tokens=99))
    with pytest.raises(SctError, match="asked with another prompt"):
        evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=6, seed=1)
    assert len(model.options) == 6  # refused before any call


def test_several_models_and_methods_make_one_comparison(oracle, tmp_path: Path):
    good = ScriptedModel("good", oracle, lambda info, s: final(info.plan))
    bad = ScriptedModel("mixed", oracle, mixed)
    result = evaluate(scripted_sct(good, bad), ["good", "mixed"], list(SUITES),
                      [Method("direct"), Method("prompt-cot")], tmp_path, n=6, plots=False)
    runs = result.summary["runs"]
    assert [r["label"] for r in runs] == ["good", "good (prompt-cot)", "mixed", "mixed (prompt-cot)"]
    assert [r["overall"]["success_rate"] for r in runs] == [1.0, 1.0, pytest.approx(1 / 3), pytest.approx(1 / 3)]
    assert len(result.records) == 4 * 12
    console = Console(record=True, width=140)
    console.print(comparison_table(result.summary))
    console.print(failure_table(result.summary))
    text = console.export_text()
    assert "Seen" in text and "Unseen" in text and "Machine Parts" in text and "Progress" in text
    row = next(line for line in text.splitlines() if line.strip().startswith("mixed (prompt-cot)"))
    progress = runs[3]["overall"]["progress_score"]
    assert runs[0]["overall"]["progress_score"] == 1.0 and 0 < progress < 1
    assert row.split("mixed (prompt-cot)")[1].split() == [  # with the difference to the first row
        "0.33", "▼.67", "0.33", "▼.67", "0.33", "▼.67", f"{progress:.2f}", f"▼{1 - progress:.2f}".replace("▼0.", "▼.")]
    failures = [line.split() for line in text.splitlines()[::-1] if line.strip().startswith("mixed ")][1]
    tokens = f"{runs[2]['overall']['mean_completion_tokens']:.0f}"
    assert failures == ["mixed", "12", "4", "2", "2", "2", "2", "0", tokens]


def test_a_suite_folder_gives_the_same_tasks_as_the_suite_name(oracle, tmp_path: Path):
    from sct_suites.export import SuiteWriter

    model = ScriptedModel("m", oracle, mixed)
    sct = scripted_sct(model)
    SuiteWriter(sct, sct.suites.get("bw-classic"), tmp_path / "suite", seed=0).build(6)
    by_folder = evaluate(sct, ["m"], [str(tmp_path / "suite")], [Method("direct")], tmp_path / "a", plots=False)
    by_name = evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path / "b", n=6, plots=False)

    def strip(records):
        return [{k: v for k, v in r.items() if k != "latency_s"} for r in records]

    assert strip(by_folder.records) == strip(by_name.records)


def test_bad_input_is_refused_before_any_call(oracle, tmp_path: Path):
    model = ScriptedModel("m", oracle, mixed)
    locked = ScriptedModel("locked", oracle, mixed, check_error=SctError("model 'locked': set LOCKED_API_KEY"))
    broken = ScriptedModel("broken", oracle, mixed, check_error=ConnectionError("refused\nmore"))
    sct = scripted_sct(model, locked, broken)
    cases = [
        (["m"], ["no-such-suite"], "unknown suite 'no-such-suite' (available: bw-align, "),
        (["m", "locked"], ["bw-classic"], "model 'locked': set LOCKED_API_KEY"),
        (["broken"], ["bw-classic"], "model 'broken': ConnectionError: refused"),
        (["m"], [str(tmp_path / "missing-folder") + "/"], "no such suite folder"),
    ]
    for models, suites, message in cases:
        with pytest.raises(SctError) as info:
            evaluate(sct, models, suites, [Method("direct")], tmp_path / "out", n=2)
        assert message in str(info.value), str(info.value)
        assert "\n" not in str(info.value)
    without_model_plugins = Sct(create_plugin_manager(env={"SCT_DISABLE_PLUGINS": "litellm,hf"}))
    with pytest.raises(UnknownComponentError, match="no plugin resolves the model 'nobody'"):
        evaluate(without_model_plugins, ["nobody"], ["bw-classic"], [Method("direct")], tmp_path / "out", n=2)
    assert model.options == [] and not (tmp_path / "out" / "results.jsonl").exists()


def test_retry_errors_reruns_only_the_failed_calls(oracle, tmp_path: Path):
    outage = {"on": True}

    def answer(info, sample):
        return ConnectionError("provider down") if outage["on"] and info.index % 2 else final(info.plan)

    model = ScriptedModel("m", oracle, answer)
    sct = scripted_sct(model)
    first = evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=6, plots=False)
    assert [r["category"] for r in first.records] == [None, "model-error"] * 3
    outage["on"] = False
    kept = evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=6, plots=False)
    assert kept.ran == 0 and len(model.options) == 6  # without the flag the errors stay
    retried = evaluate(sct, ["m"], ["bw-classic"], [Method("direct")], tmp_path, n=6, plots=False, retry_errors=True)
    assert retried.ran == 3 and len(model.options) == 9
    assert all(r["success"] for r in retried.records)
    lines = (tmp_path / "results.jsonl").read_text().splitlines()
    assert sorted(json.loads(line)["id"] for line in lines) == sorted(r["id"] for r in retried.records)
    assert not (tmp_path / "results.jsonl.tmp").exists()


def test_a_model_may_cap_the_concurrency(oracle, tmp_path: Path):
    model = ScriptedModel("serial", oracle, lambda info, s: final(info.plan), delay=0.05)
    model.max_concurrency = 1
    evaluate(scripted_sct(model), ["serial"], ["bw-classic"], [Method("direct")], tmp_path, n=4, plots=False,
             options=EvalOptions(concurrency=4))
    assert model.most_in_flight == 1
    together = threading.Barrier(4, timeout=30)  # each call waits for the other three: no timing on a busy machine

    def meet(info, sample):
        together.wait()
        return final(info.plan)

    free = ScriptedModel("free", oracle, meet)
    evaluate(scripted_sct(free), ["free"], ["bw-classic"], [Method("direct")], tmp_path, n=4, plots=False,
             options=EvalOptions(concurrency=4))
    assert free.most_in_flight == 4

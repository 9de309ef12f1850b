"""The tool-critique method: the tool loop (``sct_tools.run_agent``) and ``sct eval --method tool-critique``.

Scripted models play the model's part: one drafts a wrong plan, checks it and fixes it; one
writes malformed calls; one never stops calling.  litellm's own mock tool calls (which report
``finish_reason="stop"``) drive the loop once, so it must read ``message.tool_calls``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from sct_sdk import Plan, Sct, Task
from sct_sdk.agent import check_plan_tool
from sct_sdk.errors import SctError
from sct_sdk.listformat import format_plan
from sct_sdk.prompts import evaluation_messages

from sct_eval import EvalOptions, Method, evaluate
from sct_tools import AgentLimits, run_agent

from .test_eval_models import Oracle, completion, final, scripted_sct


def tool_call_reply(content: str | None, *calls: tuple[str, str], tokens: int = 10) -> dict:
    """A completion asking for tool calls ``(name, raw arguments)``, as a provider sends it."""
    return {"choices": [{"message": {"role": "assistant", "content": content, "tool_calls": [
        {"id": f"call_{i}", "type": "function", "function": {"name": name, "arguments": arguments}}
        for i, (name, arguments) in enumerate(calls)]}, "finish_reason": "tool_calls"}],
        "usage": {"completion_tokens": tokens, "prompt_tokens": 50}}


def broken(plan: Plan) -> Plan:
    """The plan with its first step repeated: step 2 (index 1) cannot be applied."""
    return Plan((plan[0], *plan.steps))


class Conversant:
    """A model whose reply depends on the task (found from the user turn) and the tool results so far."""

    def __init__(self, name: str, oracle: Oracle, reply):
        self.name, self.oracle, self.reply = name, oracle, reply
        self.requests: list[dict[str, Any]] = []

    def chat(self, messages: list[dict], **options: Any) -> dict:
        self.requests.append({"messages": [dict(m) for m in messages], **options})
        user = next(m for m in messages if m["role"] == "user")
        results = [json.loads(m["content"]) for m in messages if m["role"] == "tool"]
        return self.reply(self.oracle.lookup([user]), results)


def draft_then_fix(info, results):
    if not results:
        wrong = broken(info.plan)
        return tool_call_reply(f"Draft: {final(wrong)}", ("check_plan", json.dumps({"plan": format_plan(wrong)})))
    return completion(f"Fixed: {final(info.plan)}", tokens=12)


def malformed_then_answer(info, results):
    if not results:
        return tool_call_reply(None, ("check_plan", "{not json"), ("solve_everything", "{}"),
                               ("check_plan", json.dumps({"plan": 3})), ("check_plan", json.dumps({"plan": "[[fly, 1]]"})))
    return completion(final(info.plan))


def never_stops(info, results, tokens: int = 10):
    return tool_call_reply(final(info.plan), ("check_plan", json.dumps({"plan": format_plan(info.plan)})), tokens=tokens)


@pytest.fixture(scope="module")
def oracle() -> Oracle:
    return Oracle(Sct(), {"bw-classic": 4})


def _evaluate(model, tmp_path: Path, method: str = "tool-critique", **options) -> list[dict]:
    sct = scripted_sct(model)
    result = evaluate(sct, [model.name], ["bw-classic"], [Method(method)], tmp_path, n=4, plots=False,
                      options=EvalOptions(max_tokens=200, concurrency=1, **options))
    return result.records


def test_a_wrong_draft_is_checked_and_fixed_where_direct_fails(oracle, tmp_path: Path):
    model = Conversant("drafter", oracle, draft_then_fix)
    records = _evaluate(model, tmp_path / "critique")
    assert [r["success"] for r in records] == [True] * 4
    for record in records:
        assert (record["method"], record["rounds"], record["stopped"], record["agent_error"]) == ("tool-critique", 2, "answer", None)
        assert record["completion_tokens"] == 22 and record["prompt_tokens"] == 100
        assert record["settings"] == {"max_tool_calls": 4, "max_rounds": 8, "max_tokens": 200, "temperature": 0.0}
        (call,) = record["tool_calls"]
        assert (call["round"], call["name"], call["ok"], call["error"]) == (1, "check_plan", True, None)
        assert json.loads(call["arguments"])["plan"].startswith("[[")
        assert call["result"]["success"] is False and call["result"]["first_failure"]["index"] == 1
        assert call["result"]["first_failure"]["kind"] == "unsatisfied-precondition"
    # what the model saw: the tools on every request, then its own call and the validator's verdict
    first, second = model.requests[:2]
    assert [t["function"]["name"] for t in first["tools"]] == ["check_plan"] and "tool_choice" not in first
    assert first["max_tokens"] == 200 and second["max_tokens"] == 190
    assert [m["role"] for m in second["messages"]][-2:] == ["assistant", "tool"]
    assert second["messages"][-1]["tool_call_id"] == "call_0" and second["messages"][-1]["name"] == "check_plan"
    direct = _evaluate(Conversant("drafter", oracle, draft_then_fix), tmp_path / "direct", method="direct")
    assert [r["category"] for r in direct] == ["invalid-step"] * 4 and "tool_calls" not in direct[0]
    assert direct[0]["prompt_sha1"] != records[0]["prompt_sha1"]  # the tools are part of the question


def test_malformed_calls_come_back_as_structured_errors_and_the_loop_goes_on(oracle, tmp_path: Path):
    model = Conversant("clumsy", oracle, malformed_then_answer)
    records = _evaluate(model, tmp_path)
    assert all(r["success"] and r["rounds"] == 2 for r in records)
    calls = records[0]["tool_calls"]
    assert [(c["name"], c["ok"]) for c in calls] == [("check_plan", False), ("solve_everything", False),
                                                   ("check_plan", False), ("check_plan", True)]
    assert [c["error"]["kind"] for c in calls[:3]] == ["bad-arguments", "unknown-tool", "bad-arguments"]
    assert calls[0]["arguments"] == "{not json" and "not JSON" in calls[0]["error"]["message"]
    assert calls[1]["error"]["message"] == "no tool named 'solve_everything' (known tools: check_plan)"
    assert calls[2]["error"]["where"] == "$.plan"
    assert calls[3]["result"]["valid"] is False and calls[3]["result"]["first_failure"]["kind"] == "unknown-action"
    seen = [json.loads(m["content"]) for m in model.requests[1]["messages"] if m["role"] == "tool"]
    assert [s.get("error", {}).get("kind") for s in seen] == ["bad-arguments", "unknown-tool", "bad-arguments", None]


def test_a_model_that_never_stops_calling_is_stopped_by_each_limit(oracle, tmp_path: Path):
    model = Conversant("caller", oracle, never_stops)
    records = _evaluate(model, tmp_path / "calls", max_tool_calls=2, max_rounds=8)
    record = records[0]
    assert (record["stopped"], record["rounds"], len(record["tool_calls"])) == ("max-tool-calls", 3, 2)
    assert record["success"] is True  # its last answer holds the right plan, and is scored
    requests = model.requests[:3]
    assert [r.get("tool_choice") for r in requests] == [None, None, "none"]  # the tools withdrawn for the answer
    by_rounds = _evaluate(Conversant("caller", oracle, never_stops), tmp_path / "rounds", max_rounds=2)
    assert (by_rounds[0]["stopped"], by_rounds[0]["rounds"], len(by_rounds[0]["tool_calls"])) == ("max-rounds", 2, 2)


def test_the_token_budget_is_the_whole_conversations(oracle):
    sct = Sct()
    info = next(iter(oracle.by_problem.values()))
    model = Conversant("caller", oracle, lambda task, results: never_stops(task, results, tokens=100))
    task = _task(sct, info)
    run = run_agent(model, evaluation_messages(task), [_check(sct, task)], AgentLimits(max_tokens=150))
    assert (run.stopped, run.rounds, run.completion_tokens) == ("token-budget", 2, 200)
    assert [r["max_tokens"] for r in model.requests] == [150, 50]


def test_over_budget_calls_in_one_reply_get_a_limit_result_and_a_failing_model_keeps_the_draft(oracle):
    sct = Sct()
    info = next(iter(oracle.by_problem.values()))
    task = _task(sct, info)
    calls = [("check_plan", json.dumps({"plan": format_plan(info.plan)}))] * 3
    replies = iter([tool_call_reply(final(info.plan), *calls)])

    class FailsSecond:
        def chat(self, messages, **options):
            reply = next(replies, None)
            if reply is None:
                raise ConnectionError("the server went away")
            return reply

    run = run_agent(FailsSecond(), evaluation_messages(task), [_check(sct, task)], AgentLimits(max_tool_calls=2))
    assert [c.ok for c in run.tool_calls] == [True, True, False]
    assert run.tool_calls[2].error == {"kind": "limit", "where": None,
                                       "message": "the limit of 2 tool calls is reached: give your final answer"}
    assert (run.stopped, run.error, run.rounds) == ("model-error", "ConnectionError: the server went away", 2)
    assert run.content == final(info.plan)
    with pytest.raises(ConnectionError):  # nothing answered yet: the call's failure is the outcome
        run_agent(FailsSecond(), evaluation_messages(task), [_check(sct, task)])


def test_litellm_mock_tool_calls_drive_the_loop_by_tool_calls_not_finish_reason(oracle):
    from sct_litellm import LiteLLMModel

    sct = Sct()
    info = next(iter(oracle.by_problem.values()))
    task = _task(sct, info)
    call = {"id": "call_1", "type": "function",
            "function": {"name": "check_plan", "arguments": json.dumps({"plan": format_plan(info.plan)})}}
    run = run_agent(LiteLLMModel("openai/gpt-4o-mini", api_key="x"), evaluation_messages(task), [_check(sct, task)],
                    AgentLimits(max_tool_calls=2, max_rounds=5), mock_tool_calls=[call])
    assert run.finish_reason == "stop"  # litellm's mock says stop, yet every reply was a call
    assert [(c.name, c.ok, c.result["success"]) for c in run.tool_calls] == [("check_plan", True, True)] * 2
    assert (run.stopped, run.rounds) == ("max-tool-calls", 3)
    assert [m["role"] for m in run.messages].count("tool") == 2


def test_a_resume_must_use_the_same_bounds_and_bad_bounds_are_refused(oracle, tmp_path: Path):
    _evaluate(Conversant("drafter", oracle, draft_then_fix), tmp_path)
    with pytest.raises(SctError, match="run with settings .*max_tool_calls.: 4.*not .*max_tool_calls.: 1"):
        _evaluate(Conversant("drafter", oracle, draft_then_fix), tmp_path, max_tool_calls=1)
    with pytest.raises(SctError, match="--max-rounds must be an integer of at least 1, not 0"):
        EvalOptions(max_rounds=0)


def _task(sct: Sct, info) -> Task:
    from sct_suites import get_suite

    st = next(t for t in get_suite("bw-classic").tasks(4) if t.id == info.id)
    return Task(sct.domain_sources.get("blocksworld").load_domain(), st.task.problem)


def _check(sct: Sct, task: Task):
    return check_plan_tool(lambda plan: sct.validate(task, sct.parse_plan(plan, task)))

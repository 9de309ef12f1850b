"""Scripted language models for the evaluation tests, and tests of the model-call layer.

A ``ScriptedModel`` reads the task out of the evaluation prompt (its "Problem to Solve" line)
and answers by a rule over that task: the certified optimal plan, a broken variant of it, no
``<FINAL>``, garbage, an exception, a hang.  The models are registered through a throwaway
plugin, exactly as a model plugin would register them.
"""

from __future__ import annotations

import re
import sys
import threading
import time
from dataclasses import dataclass
from typing import Any, Callable

import pytest

from sct_sdk import Plan, Sct, Task, create_plugin_manager, hookimpl
from sct_sdk.listformat import format_plan
from sct_sdk.prompts import evaluation_messages

from sct_eval.calls import Call, reply_from_response, run_calls

PROBLEM_LINE = re.compile(r"### \*\*Problem to Solve\*\* ###: (.*)")


@dataclass(frozen=True)
class TaskInfo:
    """What the scripted models know about the task a prompt asks about."""

    id: str
    index: int
    suite: str
    plan: Plan  # certified optimal


class Oracle:
    """The tasks of some suites, found again from their evaluation prompts."""

    def __init__(self, sct: Sct, suites: dict[str, int], seed: int = 0):
        from sct_suites import get_suite

        self.by_problem: dict[str, TaskInfo] = {}
        for name, n in suites.items():
            for st in get_suite(name).tasks(n, seed):
                domain = sct.domain_sources.get(st.task.problem.domain_name).load_domain()
                line = _problem_line(evaluation_messages(Task(domain, st.task.problem)))
                self.by_problem[line] = TaskInfo(st.id, st.index, st.suite, st.task.plan)

    def lookup(self, messages: list[dict]) -> TaskInfo:
        return self.by_problem[_problem_line(messages)]


def _problem_line(messages: list[dict]) -> str:
    return PROBLEM_LINE.search(messages[-1]["content"]).group(1)


def completion(text: str, tokens: int | None = None) -> dict:
    """An OpenAI-style chat completion holding ``text``; tokens default to its word count."""
    return {"choices": [{"message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
            "usage": {"completion_tokens": len(text.split()) if tokens is None else tokens, "prompt_tokens": 50}}


def final(plan: Plan) -> str:
    return f"<FINAL>{format_plan(plan)}</FINAL>"


def ipc(plan: Plan) -> str:
    return "<FINAL>\n" + "".join(f"{step}\n" for step in plan) + "</FINAL>"


def mixed(info: TaskInfo, sample: int) -> str:
    """One failure category (or success) per task index, cycling with period 6."""
    plan = info.plan
    return [
        lambda: f"Here is the plan. {final(plan)}",  # success, list format
        lambda: f"<FINAL>[[wrong]]</FINAL> second thoughts: {ipc(plan)}",  # success, IPC syntax, last <FINAL>
        lambda: final(Plan((plan[0], *plan.steps))),  # step 2 repeats step 1: invalid-step at index 1
        lambda: f"I would {format_plan(plan)}",  # no-final
        lambda: "<FINAL>first pick up the block, then stack it</FINAL>",  # unparsable
        lambda: final(Plan(plan.steps[:-1])),  # valid prefix: goal-not-reached
    ][info.index % 6]()


EXPECTED_MIXED = [None, None, "invalid-step", "no-final", "unparsable", "goal-not-reached"]


class ScriptedModel:
    """A ``LanguageModel`` whose answer is ``answer(task, sample)`` (a text, a response, or an exception)."""

    def __init__(self, name: str, oracle: Oracle, answer: Callable[[TaskInfo, int], Any], delay: float = 0.0,
                 check_error: Exception | None = None):
        self.name = name
        self.oracle = oracle
        self.answer = answer
        self.delay = delay
        self.check_error = check_error
        self.options: list[dict] = []
        self.samples: dict[str, int] = {}
        self.in_flight = 0
        self.most_in_flight = 0
        self._lock = threading.Lock()

    def check(self) -> dict:
        if self.check_error is not None:
            raise self.check_error
        return {"name": self.name}

    def chat(self, messages: list[dict], **options: Any) -> Any:
        info = self.oracle.lookup(messages)
        with self._lock:
            self.options.append(options)
            sample = self.samples.get(info.id, 0)
            self.samples[info.id] = sample + 1
            self.in_flight += 1
            self.most_in_flight = max(self.most_in_flight, self.in_flight)
        try:
            if self.delay:
                time.sleep(self.delay)
            out = self.answer(info, sample)
        finally:
            with self._lock:
                self.in_flight -= 1
        if isinstance(out, BaseException):
            raise out
        return completion(out) if isinstance(out, str) else out


class ScriptedPlugin:
    """A throwaway plugin registering the given models."""

    def __init__(self, *models: ScriptedModel):
        self.models = models

    @hookimpl
    def sct_register_models(self, register):
        for model in self.models:
            register(model)


def scripted_sct(*models: ScriptedModel) -> Sct:
    return Sct(create_plugin_manager(plugins=[ScriptedPlugin(*models)]))


def cli_main(argv: list[str]) -> None:
    """``sct`` with a slow oracle model ``slow`` (bw-classic, 24 tasks): the process the kill test kills."""
    from sct_cli.main import cli

    base = Sct()
    model = ScriptedModel("slow", Oracle(base, {"bw-classic": 24}), mixed, delay=0.15)
    cli.main(argv, obj=scripted_sct(model), standalone_mode=True)


if __name__ == "__main__":
    cli_main(sys.argv[1:])


# --- the model-call layer --------------------------------------------------------------------------

@pytest.fixture(scope="module")
def oracle() -> Oracle:
    return Oracle(Sct(), {"bw-classic": 6})


def _calls(n: int = 6) -> list[Call]:
    from sct_suites import get_suite

    sct = Sct()
    out = []
    for st in get_suite("bw-classic").tasks(n):
        domain = sct.domain_sources.get("blocksworld").load_domain()
        out.append(Call(st.id, evaluation_messages(Task(domain, st.task.problem))))
    return out


def test_replies_are_read_from_dicts_and_objects():
    reply = reply_from_response(completion("hello <FINAL>[]</FINAL>", tokens=7))
    assert (reply.content, reply.completion_tokens, reply.prompt_tokens, reply.finish_reason, reply.error) == (
        "hello <FINAL>[]</FINAL>", 7, 50, "stop", None)

    class Obj:
        def __init__(self, **kw):
            self.__dict__.update(kw)

    obj = Obj(choices=[Obj(message=Obj(content="x"), finish_reason="length")], usage=Obj(completion_tokens=3))
    reply = reply_from_response(obj)
    assert (reply.content, reply.completion_tokens, reply.prompt_tokens, reply.finish_reason) == ("x", 3, None, "length")


@pytest.mark.parametrize("garbage, error", [
    (None, "malformed response (no choices)"),
    ("just a string", "malformed response (no choices)"),
    ({"choices": []}, "malformed response (no choices)"),
    ({"choices": [{"message": {"content": ["a", "b"]}}]}, "malformed response (content is list)"),
])
def test_garbage_responses_become_errors(garbage, error):
    reply = reply_from_response(garbage)
    assert reply.content is None and reply.error.startswith(error)


def test_a_message_without_content_is_an_empty_answer():
    reply = reply_from_response({"choices": [{"message": {"content": None}}]})
    assert reply.content == "" and reply.error is None and reply.completion_tokens is None


def test_calls_run_concurrently_up_to_the_bound(oracle):
    model = ScriptedModel("m", oracle, lambda info, s: final(info.plan), delay=0.1)
    calls = _calls()
    started = time.perf_counter()
    out = list(run_calls(model, calls, {"max_tokens": 9}, concurrency=3))
    elapsed = time.perf_counter() - started
    assert sorted(c.key for c, _ in out) == sorted(c.key for c in calls)
    assert model.most_in_flight == 3
    assert elapsed < 0.55  # 6 calls of 0.1 s, 3 at a time: about 0.2 s (one at a time: 0.6 s)
    assert all(o == {"max_tokens": 9} for o in model.options)


def test_errors_and_hangs_become_replies_and_the_rest_goes_on(oracle):
    def answer(info: TaskInfo, sample: int):
        if info.index == 1:
            return RuntimeError("server said no\nsecond line")
        if info.index == 2:
            time.sleep(5)  # hangs past the deadline
        return final(info.plan)

    model = ScriptedModel("m", oracle, answer)
    started = time.perf_counter()
    replies = {c.key: r for c, r in run_calls(model, _calls(), {}, concurrency=2, timeout=0.3)}
    assert time.perf_counter() - started < 2.0  # the hung call is abandoned, not waited for
    assert replies["bw-classic-0001"].error == "RuntimeError: server said no"
    assert replies["bw-classic-0002"].error == "timeout: no reply within 0.3 s"
    assert sorted(k for k, r in replies.items() if r.error is None) == [
        "bw-classic-0000", "bw-classic-0003", "bw-classic-0004", "bw-classic-0005"]

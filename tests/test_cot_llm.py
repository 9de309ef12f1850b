"""The ``llm`` CoT writer and problem paraphrasing (plugins/sct_cot) with a scripted chat model.

The model here is a test double for an external service: a small class implementing the
``LanguageModel`` protocol that answers with scripted replies and records what it was sent.
"""

from __future__ import annotations

import pytest

from .conftest import IPC_CORPUS
from sct_sdk import ConfigError, Plan, Sct, create_plugin_manager, hookimpl
from sct_sdk.components import LanguageModel
from sct_sdk.prompts import COT_SYSTEM_PROMPT
from sct_cot import CotRejectedError, LlmCotWriter, paraphrase_problem, template_setting

PLAN = "[[unstack, c, b], [stack, c, d], [pick-up, b], [stack, b, c], [pick-up, a], [stack, a, b]]"
#: a longer valid plan: c is put down and picked up again.
LONGER = ("[[unstack, c, b], [put-down, c], [pick-up, c], [stack, c, d], [pick-up, b], [stack, b, c], "
          "[pick-up, a], [stack, a, b]]")
INVALID = "[[unstack, c, b], [stack, b, c]]"  # b is not held
SHORT = "[[unstack, c, b], [stack, c, d]]"  # valid steps, goal not reached


class ScriptedModel:
    """Answers each chat call with the next scripted reply (OpenAI-style response dict)."""

    def __init__(self, replies: list[str], name: str = "scripted"):
        self.name = name
        self.replies = list(replies)
        self.calls: list[tuple[list[dict], dict]] = []

    def chat(self, messages: list[dict], **options) -> dict:
        self.calls.append((messages, options))
        content = self.replies.pop(0)
        return {"choices": [{"index": 0, "message": {"role": "assistant", "content": content}}]}


def reason(body: str, final: str | None = None) -> str:
    inner = body + (f"\n<FINAL>{final}</FINAL>" if final else "")
    return f"Let me think.\n<REASON>{inner}</REASON>"


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


@pytest.fixture(scope="module")
def task(sct):
    return sct.load_task(IPC_CORPUS / "blocks/domain.pddl", IPC_CORPUS / "blocks/probBLOCKS-4-2.pddl")


@pytest.fixture(scope="module")
def reference(sct, task) -> Plan:
    return sct.parse_plan(PLAN, task)


def writer(sct, model, **options) -> LlmCotWriter:
    return LlmCotWriter(model=model, sct=sct, **options)


def test_scripted_model_is_a_language_model():
    assert isinstance(ScriptedModel([]), LanguageModel)


def test_sends_the_papers_prompts(sct, task, reference):
    model = ScriptedModel([reason("First unstack c from b ...", PLAN)])
    writer(sct, model, samples=1, options={"temperature": 0.3}).write(task, reference)
    (messages, options), = model.calls
    assert options == {"temperature": 0.3}
    assert messages[0] == {"role": "system", "content": COT_SYSTEM_PROMPT}
    user = messages[1]["content"]
    assert user.startswith("### **Problem Setting**: ### " + template_setting(task, 0))
    assert "Predicates: [on, ?x, ?y]" in user and "[unstack, ?x, ?y]: preconditions" in user
    assert f"Correct plan of actions: {PLAN}" in user
    assert "Initial State: [[clear, a], [clear, c], [clear, d], [handempty], [on, c, b]" in user
    assert user.endswith("{<REASON><ANSWER_HERE></REASON> }")


def test_an_example_is_appended_to_the_system_prompt(sct, task, reference):
    model = ScriptedModel([reason("ok", PLAN)])
    writer(sct, model, samples=1, example="Step 1: ...").write(task, reference)
    assert model.calls[0][0][0]["content"] == COT_SYSTEM_PROMPT + "\n\n### **EXAMPLE** ###\nStep 1: ..."


def test_keeps_a_valid_cot_and_returns_its_reason(sct, task, reference):
    body = "Unstacking c frees b; stacking c on d achieves (on c d); ..."
    model = ScriptedModel([reason(body, PLAN)])
    result = writer(sct, model, samples=1).generate(task, reference)
    assert result.plan == reference and result.votes == 1
    assert result.text == f"{body}\n<FINAL>{PLAN}</FINAL>"
    assert result.samples[0].accepted and result.samples[0].verdict == "valid"


def test_a_restated_plan_without_final_is_read_and_final_appended(sct, task, reference):
    body = (f"The state [[clear, a], [clear, c], [clear, d], [handempty], [on, c, b]] shows c on b. "
            f"So the plan {PLAN} works.")
    model = ScriptedModel([reason(body)])
    text = writer(sct, model, samples=1).write(task, reference)
    assert text == f"{body}\n\n<FINAL>{PLAN}</FINAL>"


def test_final_outside_the_reason_counts(sct, task, reference):
    model = ScriptedModel([f"<REASON>c must move first.</REASON>\n<FINAL>{PLAN}</FINAL>"])
    text = writer(sct, model, samples=1).write(task, reference)
    assert text == f"c must move first.\n\n<FINAL>{PLAN}</FINAL>"


def test_rejects_invalid_plans_with_the_reason(sct, task, reference):
    model = ScriptedModel([reason("wrong", INVALID), reason("too short", SHORT), "no tags at all",
                           reason("I only talk about the blocks.")])
    with pytest.raises(CotRejectedError) as caught:
        writer(sct, model, samples=4).write(task, reference)
    verdicts = [s.verdict for s in caught.value.samples]
    assert verdicts[0].startswith("invalid plan:") and "(holding b)" in verdicts[0]
    assert verdicts[1] == "plan does not reach the goal: (on a b) (on b c) missing"
    assert verdicts[2] == "no <REASON>...</REASON> in the reply"
    assert verdicts[3] == "states no plan (no <FINAL>, no list-format plan)"
    assert not any(s.accepted for s in caught.value.samples)
    assert "sample 1: invalid plan" in str(caught.value)


def test_keeps_the_valid_sample_among_invalid_ones(sct, task, reference):
    model = ScriptedModel([reason("bad", INVALID), reason("good", PLAN), reason("bad again", SHORT)])
    result = writer(sct, model, samples=3).generate(task, reference)
    assert result.text.startswith("good") and result.plan == reference
    assert [s.accepted for s in result.samples] == [False, True, False]


def test_majority_vote_over_the_stated_plans(sct, task, reference):
    model = ScriptedModel([reason("long one", LONGER), reason("short one", PLAN), reason("long two", LONGER)])
    result = writer(sct, model, samples=3).generate(task, reference)
    assert result.votes == 2 and len(result.plan) == 8
    assert result.text.startswith("long one")  # the first sample that stated the winning plan


def test_tie_goes_to_the_shorter_plan_then_the_earlier_sample(sct, task, reference):
    model = ScriptedModel([reason("long", LONGER), reason("short", PLAN)])
    result = writer(sct, model, samples=2).generate(task, reference)
    assert result.votes == 1 and result.plan == reference and result.text.startswith("short")
    upper = PLAN.replace("unstack", "UNSTACK")  # the same plan in other letter case: one vote each, same key
    model = ScriptedModel([reason("first", upper), reason("second", PLAN)])
    result = writer(sct, model, samples=2).generate(task, reference)
    assert result.votes == 2 and result.text.startswith("first")


def test_model_by_registered_name(task, reference):
    model = ScriptedModel([reason("ok", PLAN)], name="scripted-test-model")

    class ModelPlugin:
        @hookimpl
        def sct_register_models(self, register):
            register(model)

    sct = Sct(create_plugin_manager(plugins=[ModelPlugin()]))
    assert sct.cot_writers.get("llm").model is None
    text = LlmCotWriter(model="scripted-test-model", sct=sct, samples=1).write(task, reference)
    assert text.startswith("ok") and len(model.calls) == 1


def test_without_a_model_the_error_says_what_to_configure(sct, task, reference):
    with pytest.raises(ConfigError, match="needs a language model"):
        LlmCotWriter(sct=sct).write(task, reference)
    with pytest.raises(ConfigError, match="samples"):
        LlmCotWriter(model=ScriptedModel([]), sct=sct, samples=0).write(task, reference)


def test_several_choices_in_one_response_are_samples(sct, task, reference):
    class TwoChoices(ScriptedModel):
        def chat(self, messages, **options):
            self.calls.append((messages, options))
            return {"choices": [{"message": {"content": reason("a", LONGER)}},
                                {"message": {"content": reason("b", PLAN)}}]}

    model = TwoChoices([])
    result = writer(sct, model, samples=2).generate(task, reference)
    assert len(model.calls) == 1 and len(result.samples) == 2 and result.plan == reference


# --- paraphrasing -----------------------------------------------------------------------------------


def test_template_paraphrase_is_deterministic_and_varies(task):
    texts = {seed: paraphrase_problem(task, seed) for seed in range(8)}
    assert paraphrase_problem(task, 3) == texts[3]
    assert len(set(texts.values())) >= 2
    for text in texts.values():
        assert "a, b, c and d" in text and "pick-up, put-down, stack and unstack" in text


def test_model_paraphrase_used_when_it_keeps_every_name(task):
    rephrased = "In blocks, the objects a, b, c and d can be moved with pick-up, put-down, stack and unstack."
    model = ScriptedModel([rephrased])
    assert paraphrase_problem(task, 0, model) == rephrased
    sent = model.calls[0][0][1]["content"]
    assert template_setting(task, 0) in sent


def test_model_paraphrase_that_drops_a_name_is_not_used(task):
    model = ScriptedModel(["Move the blocks a, b and c around with the usual actions."])
    assert paraphrase_problem(task, 0, model) == template_setting(task, 0)


def test_llm_writer_paraphrases_with_the_model_when_asked(sct, task, reference):
    rephrased = "Objects a, b, c and d; actions pick-up, put-down, stack and unstack; reach the goal."
    model = ScriptedModel([rephrased, reason("ok", PLAN)])
    writer(sct, model, samples=1, paraphrase=True).write(task, reference)
    assert len(model.calls) == 2
    assert model.calls[1][0][1]["content"].startswith(f"### **Problem Setting**: ### {rephrased}")

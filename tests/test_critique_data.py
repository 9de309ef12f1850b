"""Tool-critique traces (``sct data build --cot tool-critique``): the conversations, the tokenizer
built for them, and SFT's loss on the assistant's turns only (tool calls and answer, not the
tool's result)."""

from __future__ import annotations

import json
from collections import Counter

import pytest

from sct_sdk import Sct
from sct_sdk.errors import SctError
from sct_sdk.model import Task

pytest.importorskip("datasets")


@pytest.fixture(scope="module")
def critique_data(tmp_path_factory):
    from sct_data import BuildConfig, build_dataset, single_domain_mix

    sct = Sct()
    out = tmp_path_factory.mktemp("data") / "critique"
    mix = single_domain_mix(sct, domain="blocksworld", n=40, held_out=0.1, weights=(1, 0, 0, 0), max_length=16,
                            suite="bw-small", distribution="natural")
    build_dataset(sct, out, BuildConfig(mix=mix, cot="tool-critique", prompt_style="compact", suboptimal=0.0),
                  workers=1)
    return out


def _task(sct: Sct, row: dict) -> Task:
    domain = sct.domain_sources.get("blocksworld").load_domain()
    return Task(domain, sct.parse_problem(row["problem_pddl"], domain, row["id"]))


def test_each_row_drafts_checks_and_answers_with_the_validators_verdict(critique_data):
    from sct_train.rows import load_rows

    sct = Sct()
    rows = load_rows(critique_data)
    verdicts = Counter()
    for row in rows:
        user, call_turn, tool_turn, answer = row["messages"]
        assert [m["role"] for m in row["messages"]] == ["user", "assistant", "tool", "assistant"]
        assert call_turn["content"] == "" and tool_turn["tool_call_id"] == call_turn["tool_calls"][0]["id"]
        (call,) = call_turn["tool_calls"]
        assert call["function"]["name"] == "check_plan" == tool_turn["name"]
        task = _task(sct, row)
        draft = sct.parse_plan(json.loads(call["function"]["arguments"])["plan"], task)
        # the tool's result is the validator's verdict on the draft, as the evaluation's tool gives it
        assert json.loads(tool_turn["content"]) == sct.validate(task, draft).to_dict()
        final = sct.parse_plan(answer["content"], task)
        assert answer["content"].startswith("<FINAL>[[") and sct.validate(task, final).success
        verdicts[json.loads(tool_turn["content"])["success"]] += 1
        if json.loads(tool_turn["content"])["success"]:
            assert draft == final  # a passing draft is the answer
        assert [t["function"]["name"] for t in json.loads(row["tools"])] == ["check_plan"]
    assert 0.3 < verdicts[False] / len(rows) < 0.7  # about half the drafts are wrong (WRONG_DRAFTS)


def test_a_rebuild_writes_the_same_conversations(critique_data, tmp_path):
    from sct_data import BuildConfig, build_dataset, single_domain_mix

    sct = Sct()
    mix = single_domain_mix(sct, domain="blocksworld", n=40, held_out=0.1, weights=(1, 0, 0, 0), max_length=16,
                            suite="bw-small", distribution="natural")
    build_dataset(sct, tmp_path, BuildConfig(mix=mix, cot="tool-critique", prompt_style="compact", suboptimal=0.0),
                  workers=1)
    assert (tmp_path / "train.jsonl").read_text() == (critique_data / "train.jsonl").read_text()


def test_mutations_always_fail_and_keep_the_plans_steps():
    import random

    from sct_data.critique import mutated
    from sct_suites import get_suite

    sct = Sct()
    for st in get_suite("bw-small").tasks(12):
        task = Task(sct.domain_sources.get("blocksworld").load_domain(), st.task.problem)
        draft = mutated(st.task.plan, random.Random(st.index), lambda p: sct.validate(task, p).success)
        assert draft is not None and not sct.validate(task, draft).success
        assert abs(len(draft) - len(st.task.plan)) <= 1 and set(draft.steps) <= set(st.task.plan.steps)


def test_the_tokenizer_built_for_the_rows_encodes_the_rendered_conversation_exactly(critique_data, tmp_path):
    pytest.importorskip("transformers")
    from sct_hf import conversation_texts
    from sct_hf.tiny import tool_call_block, train_tokenizer
    from sct_train.rows import load_rows

    rows = load_rows(critique_data)
    texts = [t for row in rows for t in conversation_texts(row["messages"], json.loads(row["tools"]))]
    tokenizer = train_tokenizer(texts, "word")
    row = rows[0]
    rendered = tokenizer.apply_chat_template(row["messages"], tools=json.loads(row["tools"]), tokenize=False)
    assert tool_call_block(row["messages"][1]["tool_calls"][0]) in rendered
    ids = tokenizer(rendered, add_special_tokens=False)["input_ids"]
    assert tokenizer.unk_token_id not in ids and tokenizer.decode(ids) == rendered


def test_sft_learns_the_call_and_the_answer_not_the_tool_result(critique_data, tmp_path):
    pytest.importorskip("trl")
    from sct_hf import build_tiny_model, conversation_texts
    from sct_hf.tiny import tool_call_block
    from sct_train.rows import answer_text, load_rows
    from sct_train.settings import SFTSettings
    from sct_train.sft import sft_trainer

    rows = load_rows(critique_data)
    texts = [t for row in rows for t in conversation_texts(row["messages"], json.loads(row["tools"]))]
    base = build_tiny_model(tmp_path / "base", texts, hidden_size=32, num_layers=1, num_heads=2)
    settings = SFTSettings(model=str(base), data=str(critique_data), output_dir=str(tmp_path / "sft"), max_steps=1,
                           per_device_batch_size=2, gradient_accumulation_steps=1)
    trainer, _ = sft_trainer(settings)
    tokenizer = trainer.processing_class
    example = trainer.train_dataset[0]
    learned = tokenizer.decode([t for t, keep in zip(example["input_ids"], example["labels"]) if keep != -100])
    row = rows[0]
    assert learned == f"{tool_call_block(row['messages'][1]['tool_calls'][0])}</s>{answer_text(row)}</s>"
    assert row["messages"][2]["content"][:20] not in learned  # the validator's verdict is context, not a target

    plain = tmp_path / "plain"  # a model whose template marks no assistant turns is refused for tool rows
    tokenizer.chat_template = tokenizer.chat_template.replace("{% generation %}", "").replace("{% endgeneration %}", "")
    tokenizer.save_pretrained(base)
    with pytest.raises(SctError, match="marks no assistant turns"):
        sft_trainer(SFTSettings(model=str(base), data=str(critique_data), output_dir=str(plain), max_steps=1))


def test_a_call_is_rendered_the_same_from_json_text_or_a_mapping_and_parses_back(critique_data):
    """The rows hold OpenAI's JSON-text arguments, the local model's history hands templates
    mappings: the model must see its calls as it learned to write them."""
    pytest.importorskip("transformers")
    from sct_hf import conversation_texts
    from sct_hf.messages import template_messages
    from sct_hf.tiny import train_tokenizer
    from sct_hf.toolcalls import parse_tool_calls
    from sct_train.rows import load_rows

    row = load_rows(critique_data)[0]
    tokenizer = train_tokenizer(conversation_texts(row["messages"], json.loads(row["tools"])), "word")
    as_text = tokenizer.apply_chat_template(row["messages"][:3], tokenize=False)
    as_mapping = tokenizer.apply_chat_template(template_messages(row["messages"][:3]), tokenize=False)
    assert as_text == as_mapping
    written = as_text.split("<|assistant|>\n")[1].split("</s>")[0]
    content, (call,) = parse_tool_calls(written)
    assert content == "" and call["function"] == row["messages"][1]["tool_calls"][0]["function"]

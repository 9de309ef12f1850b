"""Prompt styles: the paper's integer names, the compact style, and the style that travels with a model
from its training data through SFT into ``sct eval``."""

from __future__ import annotations

import json

import pytest

from sct_sdk import Sct, SctError
from sct_sdk.listformat import paper_names
from sct_sdk.prompts import (
    MODEL_PROMPT_FILE, PROMPT_STYLES, record_prompt_style, recorded_prompt_style, task_messages,
)

DOMAIN = "blocksworld"
PROBLEM = """(define (problem two) (:domain blocksworld)
  (:objects r0 t1 b2 b3)
  (:init (robot r0) (table t1) (obj b2) (obj b3) (hand_free r0)
         (on-table b2 t1) (above b3 b2) (top b3))
  (:goal (and (on-table b3 t1) (above b2 b3) (top b2) (hand_free r0))))"""


@pytest.fixture(scope="module")
def task():
    sct = Sct()
    domain = sct.domain_sources.get(DOMAIN).load_domain()
    from sct_sdk.model import Task

    return Task(domain, sct.parse_problem(PROBLEM, domain, "two.pddl"))


def test_paper_names_number_objects_only_when_every_number_is_unique():
    assert paper_names(["r0", "t1", "b2", "b13"]) == {"r0": "0", "t1": "1", "b2": "2", "b13": "13"}
    assert paper_names(["cup1", "box1"]) == {}  # two objects would share 1
    assert paper_names(["rooma", "b2"]) == {}  # rooma has no number
    assert paper_names(["b02"]) == {}  # a leading zero does not read back


def test_compact_style_is_the_states_without_type_facts(task):
    assert task_messages(task, "compact") == [{"role": "user", "content": (
        "Initial State: [[above, 3, 2], [hand_free, 0], [on-table, 2, 1], [top, 3]]\n"
        "Goal State: [[on-table, 3, 1], [above, 2, 3], [top, 2], [hand_free, 0]]")}]  # the goal in file order


def test_paper_style_is_the_papers_prompt_with_its_integers(task):
    system, user = task_messages(task, "paper")
    assert system["role"] == "system" and system["content"].startswith("You are a robot assistant.")
    assert "Initial State: [[above, 3, 2], [hand_free, 0], [obj, 2], [obj, 3], [on-table, 2, 1], [robot, 0]" in user["content"]
    assert "### **Possible Actions** ###" in user["content"]


def test_an_answer_in_integers_validates_against_the_pddl_task(task):
    sct = Sct()
    plan = sct.parse_plan("<FINAL>[[unstack, 3, 2, 0], [put-down, 3, 1, 0], [pick-up, 2, 1, 0], [stack, 2, 3, 0]]"
                          "</FINAL>", task)
    assert [str(step) for step in plan][0] == "(unstack b3 b2 r0)"
    assert sct.validate(task, plan).success


def test_unknown_style_names_the_styles(task):
    with pytest.raises(SctError, match=r"unknown prompt style 'verse' \(styles: paper, compact\)"):
        task_messages(task, "verse")
    assert list(PROMPT_STYLES) == ["paper", "compact"]


def test_a_model_directory_records_its_style(tmp_path):
    assert recorded_prompt_style(tmp_path) is None
    record_prompt_style(tmp_path, "compact")
    assert json.loads((tmp_path / MODEL_PROMPT_FILE).read_text()) == {"prompt_style": "compact"}
    assert recorded_prompt_style(tmp_path) == "compact"
    record = tmp_path / MODEL_PROMPT_FILE
    record.write_text('{"prompt_style": "haiku"}')
    with pytest.raises(SctError) as raised:
        recorded_prompt_style(tmp_path)
    assert str(raised.value) == f"{record}: unknown prompt style 'haiku' (styles: paper, compact)"
    for text in ("[1, 2]", '{"style": "compact"}', "not json"):
        record.write_text(text)
        with pytest.raises(SctError) as raised:
            recorded_prompt_style(tmp_path)
        assert str(raised.value) == f'{record}: not a prompt-style record (expected {{"prompt_style": NAME}})'


@pytest.fixture(scope="module")
def compact_data(tmp_path_factory, sct):
    pytest.importorskip("datasets")
    from sct_data import BuildConfig, build_dataset, single_domain_mix

    out = tmp_path_factory.mktemp("data") / "compact"
    mix = single_domain_mix(sct, domain="blocksworld", n=16, held_out=0.2, weights=(1, 0, 0, 0), max_length=16,
                            suite="bw-small", distribution="natural")
    build_dataset(sct, out, BuildConfig(mix=mix, cot="none", prompt_style="compact"), workers=1)
    return out


def test_rows_are_built_in_the_style_and_record_it(compact_data):
    from sct_train.rows import load_rows

    rows = load_rows(compact_data)
    assert len(rows) == 16 and {row["prompt_style"] for row in rows} == {"compact"}
    for row in rows:
        user, answer = row["messages"]
        assert user["role"] == "user" and user["content"].startswith("Initial State: [[")
        assert "b2" not in answer["content"] and answer["content"].startswith("<FINAL>[[")
        assert row["family"] in ("stack", "unstack", "reorder") and 2 <= row["optimal_length"] <= 16


def test_the_style_travels_from_the_data_through_sft_into_eval(compact_data, tmp_path):
    pytest.importorskip("trl")
    from sct_eval import EvalOptions, Method, evaluate
    from sct_hf import HFModel, build_tiny_model
    from sct_train import train_sft
    from sct_train.rows import load_rows
    from sct_train.settings import SFTSettings

    texts = [m["content"] for row in load_rows(compact_data) for m in row["messages"]]
    base = build_tiny_model(tmp_path / "base", texts, hidden_size=32, num_layers=1, num_heads=2,
                            max_position_embeddings=512)
    assert HFModel(base).prompt_style is None  # built, never trained: no style recorded
    summary = train_sft(SFTSettings(model=str(base), data=str(compact_data), output_dir=str(tmp_path / "sft"),
                                    max_steps=1, per_device_batch_size=2, gradient_accumulation_steps=1))
    assert summary.prompt_style == "compact"
    assert recorded_prompt_style(summary.model) == "compact" and HFModel(summary.model).prompt_style == "compact"

    result = evaluate(Sct(), [summary.model, str(base)], [str(compact_data)], [Method("direct")], tmp_path / "eval",
                      n=2, options=EvalOptions(max_tokens=8, concurrency=1), plots=False,
                      names={summary.model: "base+sft"})
    by_model = {}
    for record in result.records:
        by_model.setdefault(record["model"], []).append(record)
    assert {r["model_name"] for r in by_model[summary.model]} == {"base+sft"}
    assert result.summary["prompt_styles"] == {summary.model: {"style": "compact", "recorded": True},
                                               str(base): {"style": "paper", "recorded": False}}
    assert [run["label"] for run in result.summary["runs"]] == ["base+sft", str(base)]

"""``sct eval`` through the real model plugins: a tiny local Hugging Face model, in-process and
behind ``sct serve`` reached through litellm, and litellm's checks of bad model strings.

The tiny planner is randomly initialised, so nearly every answer is a failure; what matters is
that every call is made, scored with its category, and the run completes.  The tiny critic has
learnt one tool-critique conversation by heart, so its tool call, the verdict and the answer are
known exactly.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
from click.testing import CliRunner

from sct_sdk import Sct
from sct_sdk.prompts import evaluation_messages

from sct_cli.main import cli

from sct_eval import FAILURE_CATEGORIES
from sct_eval.sources import load_tasks

pytest.importorskip("sct_hf")
pytest.importorskip("sct_litellm")


@pytest.fixture(scope="module")
def tiny_model(tmp_path_factory) -> Path:
    """A 1-layer Llama-config model whose word-level tokenizer knows the bw-classic prompts."""
    from sct_hf import build_tiny_model

    sct = Sct()
    texts = [m["content"] for t in load_tasks(sct, "bw-classic", 4) for m in evaluation_messages(t.task)]
    out = tmp_path_factory.mktemp("models") / "tiny-planner"
    return build_tiny_model(out, [*texts, "<FINAL> [[pick-up, 1, 2, 0]] </FINAL>"], hidden_size=32, num_layers=1,
                            num_heads=2, max_position_embeddings=2048)


def _check_completed_run(data: dict, n: int) -> None:
    run = data["runs"][0]
    overall = run["overall"]
    assert overall["n"] == n
    assert overall["successes"] + sum(overall["failures"].values()) == n
    assert set(overall["failures"]) == set(FAILURE_CATEGORIES)
    assert overall["mean_completion_tokens"] is not None and 0 < overall["mean_completion_tokens"] <= 12


def test_a_local_model_directory_is_evaluated_in_process(tiny_model: Path, tmp_path: Path):
    result = CliRunner().invoke(cli, ["eval", "--model", str(tiny_model), "--suite", "bw-classic", "--n", "3",
                                      "--max-tokens", "12", "--out", str(tmp_path), "--json", "--no-plot"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    _check_completed_run(data, 3)
    assert data["runs"][0]["overall"]["failures"]["model-error"] == 0
    records = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert all(r["model_name"] == "tiny-planner" and r["finish_reason"] in ("stop", "length") for r in records)
    assert "Loading weights" not in result.stderr  # transformers' bar stays off sct's terminal


@contextmanager
def served(model: Path):
    """``sct serve MODEL --port 0`` in a child process; yields its litellm model string."""
    exe = Path(sys.executable).with_name("sct")
    server = subprocess.Popen([str(exe), "serve", str(model), "--port", "0"], stderr=subprocess.PIPE, text=True)
    try:
        url = None
        deadline = time.monotonic() + 120
        while url is None and time.monotonic() < deadline:
            line = server.stderr.readline()
            if not line and server.poll() is not None:
                break
            found = re.search(r"api_base='(http://[^']+)'", line)
            url = found.group(1) if found else None
        assert url, "sct serve did not start"
        yield f"openai/{model.name}@{url}"
    finally:
        server.terminate()
        server.wait(timeout=30)


@pytest.mark.slow  # `sct serve` in a child process for one evaluation (about 10 s of CPU)
def test_a_served_model_is_evaluated_through_litellm(tiny_model: Path, tmp_path: Path):
    with served(tiny_model) as spec:
        result = CliRunner().invoke(cli, ["eval", "--model", spec, "--suite", "bw-classic", "--n", "3",
                                          "--max-tokens", "12", "--out", str(tmp_path), "--json", "--no-plot",
                                          "--concurrency", "2"])
        assert result.exit_code == 0, result.output
        data = json.loads(result.stdout)
        _check_completed_run(data, 3)
        assert data["runs"][0]["label"] == spec and data["runs"][0]["overall"]["failures"]["model-error"] == 0


@pytest.fixture(scope="module")
def critic_model(tmp_path_factory) -> tuple[Path, list[dict]]:
    """A tiny model that has learnt one tool-critique conversation by heart (bw-classic's first task,
    compact prompt): it calls ``check_plan`` on a wrong draft, reads the verdict, answers the plan."""
    import torch
    from transformers import AutoModelForCausalLM, AutoTokenizer

    from sct_data.critique import critique_messages
    from sct_hf import build_tiny_model, conversation_texts
    from sct_sdk.prompts import record_prompt_style, task_messages

    sct = Sct()
    task = load_tasks(sct, "bw-classic", 1)[0].task
    plan = sct.solve(task, "astar", optimal=True).plan
    seed = next(f"e2e-{i}" for i in range(50)  # a seed whose draft is mutated: the verdict is a failure
                if not json.loads(critique_messages(sct, task, plan, [], f"e2e-{i}")[0][1]["content"])["success"])
    messages, tools = critique_messages(sct, task, plan, task_messages(task, "compact"), seed)
    out = build_tiny_model(tmp_path_factory.mktemp("models") / "tiny-critic", conversation_texts(messages, tools),
                           hidden_size=64, num_layers=2, num_heads=4, max_position_embeddings=1024)
    record_prompt_style(out, "compact")
    tokenizer, model = AutoTokenizer.from_pretrained(out), AutoModelForCausalLM.from_pretrained(out)
    encoded = tokenizer.apply_chat_template(messages, tools=tools, return_dict=True, return_assistant_tokens_mask=True)
    ids = torch.tensor([encoded["input_ids"]])
    labels = torch.where(torch.tensor([encoded["assistant_masks"]]) == 1, ids, -100)
    torch.manual_seed(0)
    optimizer = torch.optim.AdamW(model.parameters(), lr=1e-2)
    for _ in range(300):  # until greedy decoding repeats the assistant's turns
        loss = model(input_ids=ids, labels=labels).loss
        loss.backward()
        optimizer.step()
        optimizer.zero_grad()
    model.save_pretrained(out)
    return out, messages


@pytest.mark.slow  # 300 training steps of the critic and a server in a child process (about 18 s of CPU)
def test_tool_critique_against_a_served_model_calls_the_tool_and_is_scored(critic_model, tmp_path: Path):
    model, learnt = critic_model
    with served(model) as spec:
        result = CliRunner().invoke(cli, ["eval", "--model", spec, "--suite", "bw-classic", "--n", "1",
                                          "--method", "tool-critique", "--max-tokens", "300", "--max-tool-calls", "2",
                                          "--max-rounds", "3", "--out", str(tmp_path), "--json", "--no-plot"])
    assert result.exit_code == 0, result.output
    run = json.loads(result.stdout)["runs"][0]
    assert run["method"] == "tool-critique" and run["overall"]["mean_tool_calls"] == 1
    [record] = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert record["settings"] == {"max_tool_calls": 2, "max_rounds": 3, "max_tokens": 300, "temperature": 0.0}
    # the call went over HTTP as text, came back as a tool call, was run and recorded with its verdict
    [call] = record["tool_calls"]
    draft = json.loads(learnt[-3]["tool_calls"][0]["function"]["arguments"])
    assert (call["round"], call["name"], call["ok"], json.loads(call["arguments"])) == (1, "check_plan", True, draft)
    assert call["result"] == json.loads(learnt[-2]["content"]) and call["result"]["success"] is False
    assert (record["rounds"], record["stopped"], record["agent_error"]) == (2, "answer", None)
    assert record["completion"] == learnt[-1]["content"] and record["success"] is True  # the plan after the verdict


@pytest.mark.parametrize("spec, env, message", [
    ("openai/gpt-4o", {"OPENAI_API_KEY": None}, "error: model 'openai/gpt-4o': set OPENAI_API_KEY in the environment"),
    ("openai/tiny@http://127.0.0.1:9/v1", {}, "error: model 'openai/tiny': cannot reach the server at "
                                              "http://127.0.0.1:9/v1"),
    ("nosuchprovider/xyz", {}, "error: model 'nosuchprovider/xyz': no model directory at nosuchprovider/xyz, and "
                               "litellm cannot tell which provider serves it"),
])
def test_bad_model_strings_stop_before_any_work_with_exit_2(spec, env, message, tmp_path: Path, monkeypatch):
    for name, value in env.items():
        monkeypatch.delenv(name, raising=False) if value is None else monkeypatch.setenv(name, value)
    result = CliRunner().invoke(cli, ["eval", "--model", spec, "--suite", "bw-classic", "--out", str(tmp_path)])
    assert result.exit_code == 2
    assert result.stderr.startswith(message) and result.stderr.count("\n") == 1
    assert not (tmp_path / "results.jsonl").exists()

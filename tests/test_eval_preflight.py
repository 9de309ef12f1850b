"""``sct eval`` before the run: the server's model list, the model's context, a resume across
server ports; and the verdicts of plan-reading mistakes."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from sct_cli.main import cli
from sct_eval import EvalOptions, Method, evaluate
from sct_eval.scoring import INVALID_STEP, UNPARSABLE, score_completion
from sct_sdk import Sct, SctError

from .test_eval_models import Oracle, ScriptedModel, mixed, scripted_sct
from .test_litellm import api  # noqa: F401 (the fixture)
from .test_plan_formats import TASK

SERVED = [{"id": "scripted", "object": "model"}, {"id": "other", "object": "model"}]


def test_a_model_the_server_does_not_serve_is_exit_2_before_the_run(api, tmp_path: Path):  # noqa: F811
    server = api(models=SERVED)
    with pytest.raises(SctError, match=rf"^model 'openai/scripted-typo': the server at {server.url} does not serve "
                                       r"'scripted-typo'; it serves 'scripted', 'other'$"):
        evaluate(Sct(), [f"openai/scripted-typo@{server.url}"], ["bw-classic"], [Method("direct")], tmp_path, n=1)
    result = CliRunner().invoke(cli, ["eval", "--model", f"openai/scripted-typo@{server.url}", "--suite", "bw-classic",
                                      "--n", "1", "--out", str(tmp_path)])
    assert result.exit_code == 2 and result.stderr.count("\n") == 1 and "does not serve" in result.stderr
    assert server.requests == [] and not (tmp_path / "results.jsonl").exists()


def test_max_tokens_beyond_the_context_is_refused_before_the_run(api, tmp_path: Path):  # noqa: F811
    server = api(models=[{"id": "scripted", "object": "model", "max_model_len": 512}])
    spec = f"openai/scripted@{server.url}"
    with pytest.raises(SctError, match=rf"^model '{spec}': --max-tokens 16384 leaves no room for the prompt in its "
                                       r"context of 512 tokens; pass --max-tokens well below 512$"):
        evaluate(Sct(), [spec], ["bw-classic"], [Method("direct")], tmp_path, n=1)
    assert server.requests == []
    done = evaluate(Sct(), [spec], ["bw-classic"], [Method("direct")], tmp_path, n=1, plots=False,
                    options=EvalOptions(max_tokens=100))
    assert done.ran == 1 and server.requests[0]["max_tokens"] == 100

    local = ScriptedModel("local", Oracle(Sct(), {"bw-classic": 1}), mixed)
    local.context_length = 1024  # as a local model tells its positions
    with pytest.raises(SctError, match="^model 'local': --max-tokens 1024 leaves no room"):
        evaluate(scripted_sct(local), ["local"], ["bw-classic"], [Method("direct")], tmp_path / "local", n=1,
                 options=EvalOptions(max_tokens=1024))
    assert local.options == []


def test_a_server_restarted_on_another_port_resumes_the_run(api, tmp_path: Path):  # noqa: F811
    first, restarted = api(models=SERVED), api(models=SERVED)
    assert first.url != restarted.url
    before = evaluate(Sct(), [f"openai/scripted@{first.url}"], ["bw-classic"], [Method("direct")], tmp_path, n=2,
                      plots=False)
    assert before.ran == 2 and len(first.requests) == 2
    after = evaluate(Sct(), [f"openai/scripted@{restarted.url}"], ["bw-classic"], [Method("direct")], tmp_path, n=2,
                     plots=False)
    assert after.ran == 0 and restarted.requests == []
    assert after.summary["runs"][0]["overall"] == before.summary["runs"][0]["overall"]
    assert after.summary["runs"][0]["model"] == f"openai/scripted@{restarted.url}"
    other = evaluate(Sct(), [f"openai/other@{restarted.url}"], ["bw-classic"], [Method("direct")], tmp_path, n=2,
                     plots=False)
    assert other.ran == 2 and len(restarted.requests) == 2  # another model is another run
    ids = [json.loads(line)["id"] for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert sorted(ids) == ["openai/other|direct|bw-classic|bw-classic-0000", "openai/other|direct|bw-classic|bw-classic-0001",
                           "openai/scripted|direct|bw-classic|bw-classic-0000",
                           "openai/scripted|direct|bw-classic|bw-classic-0001"]


def test_an_integer_naming_no_object_is_an_invalid_step_like_a_wrong_name():
    for plan in ("[[unstack, 3, 9, 0]]", "[[unstack, 3, b9, 0]]"):
        verdict = score_completion(Sct(), f"<FINAL>{plan}</FINAL>", TASK)
        assert verdict.category == INVALID_STEP and "unknown object '" in verdict.detail


def test_a_verdicts_detail_quotes_little_of_a_huge_answer():
    huge = "9" * 1_000_000
    for answer, category in [(f"<FINAL>[[unstack, 3, {huge}, 0]]</FINAL>", INVALID_STEP),
                             (f"<FINAL>[[unstack, 3, 7, 0]] {huge}</FINAL>", UNPARSABLE),
                             (f"<FINAL>(unstack{huge}</FINAL>", UNPARSABLE)]:
        verdict = score_completion(Sct(), answer, TASK)
        assert verdict.category == category and len(verdict.detail) < 400, verdict.detail[:500]


def test_a_missing_model_folder_is_named_as_such(tmp_path: Path):
    for spec, why in [(str(tmp_path / "models" / "base"), "no such folder"), (str(tmp_path), "holds no config.json")]:
        result = CliRunner().invoke(cli, ["eval", "--model", spec, "--suite", "bw-classic", "--n", "1",
                                          "--out", str(tmp_path / "out")])
        assert result.exit_code == 2 and result.stderr.count("\n") == 1, result.stderr
        assert result.stderr.startswith(f"error: model '{spec}': no model directory at {spec} (") and why in result.stderr


def test_a_local_model_refuses_max_tokens_beyond_its_positions(tmp_path: Path):
    pytest.importorskip("torch")
    from sct_hf import build_tiny_model

    path = build_tiny_model(tmp_path / "tiny", ["unstack b3 b7 r0", "stack b3 b4 r0"], hidden_size=16, num_layers=1,
                            num_heads=2, max_position_embeddings=256)
    result = CliRunner().invoke(cli, ["eval", "--model", str(path), "--suite", "bw-classic", "--n", "1",
                                      "--out", str(tmp_path / "out")])
    assert result.exit_code == 2 and result.stderr.count("\n") == 1, result.stderr
    assert result.stderr == (f"error: model '{path}': --max-tokens 16384 leaves no room for the prompt in its context "
                             "of 256 tokens; pass --max-tokens well below 256\n")

"""``sct domain induce``: outputs, report and exit codes, with a scripted model plugged in."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from sct_cli.main import cli

from sct_sdk import default_sct, hookimpl

from .test_induce import BLOCKS, SYNTAX_ERROR, ScriptedModel, demonstrations, fenced


class _ScriptedModels:
    """A throwaway plugin that resolves the model string ``scripted`` to a scripted model."""

    def __init__(self, model: ScriptedModel):
        self.model = model

    @hookimpl
    def sct_resolve_model(self, sct, spec):
        return self.model if spec == "scripted" else None


@pytest.fixture
def scripted():
    """Install a scripted model for one test: call with its replies, get the model back."""
    pm = default_sct().pm
    plugins = []

    def install(*replies: str) -> ScriptedModel:
        model = ScriptedModel(*replies)
        plugin = _ScriptedModels(model)
        pm.register(plugin)
        plugins.append(plugin)
        return model

    yield install
    for plugin in plugins:
        pm.unregister(plugin)


@pytest.fixture
def demos_file(tmp_path):
    path = tmp_path / "demos.json"
    path.write_text(json.dumps(demonstrations()), encoding="utf-8")
    return str(path)


def invoke(*args: str):
    return CliRunner().invoke(cli, ["domain", "induce", *args])


def test_success_writes_the_pruned_domain_and_the_report(scripted, demos_file, tmp_path):
    scripted(SYNTAX_ERROR, fenced(BLOCKS))
    out = tmp_path / "out"
    result = invoke("--from-demos", demos_file, "--model", "scripted", "--out", str(out))
    assert result.exit_code == 0, result.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "success" and report["model"] == "scripted" and report["repairs"] == 1
    assert [it["prompt_kind"] for it in report["iterations"]] == ["generate", "repair"]
    assert report["iterations"][0]["errors"][0]["kind"] == "parse"
    assert report["iterations"][1]["repairs"] == report["iterations"][0]["errors"][0]
    assert [r["literal"] for r in report["pruning"]["removals"]] == ["obj", "robot", "(table ?t)"]
    domain = (out / "domain.pddl").read_text()
    assert domain == report["domain"] and "(obj " not in domain and "(obj " in report["unpruned_domain"]
    assert "passes every check (1 repair(s), pruning removed 3 component(s))" in result.stderr


def test_giving_up_exits_1_and_leaves_no_domain(scripted, demos_file, tmp_path):
    scripted(SYNTAX_ERROR, SYNTAX_ERROR)
    out = tmp_path / "out"
    out.mkdir()
    (out / "domain.pddl").write_text("stale")
    result = invoke("--from-demos", demos_file, "--model", "scripted", "--out", str(out), "--max-repairs", "1")
    assert result.exit_code == 1
    assert "error: gave up after 1 repair(s): the domain of iteration 1 still fails 1 check(s)" in result.stderr
    assert not (out / "domain.pddl").exists()
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "gave-up" and len(report["iterations"]) == 2


def test_json_report_on_stdout_and_text_only_input(scripted, tmp_path):
    text = tmp_path / "task.txt"
    text.write_text("Blocks on a table and one robot arm.")
    model = scripted(BLOCKS)
    result = invoke("--from-text", str(text), "--model", "scripted", "--json")
    assert result.exit_code == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["status"] == "success"
    assert report["pruning"]["skipped"] == "no demonstrations or problems to check removals against"
    assert "Blocks on a table and one robot arm." in model.prompts[0]


def test_domain_on_stdout_without_out(scripted, demos_file):
    scripted(BLOCKS)
    result = invoke("--from-demos", demos_file, "--model", "scripted", "--no-prune")
    assert result.exit_code == 0
    assert result.stdout.startswith("(define (domain blocksworld)") and "(obj ?b)" in result.stdout


@pytest.mark.parametrize("args, message", [
    ((), "error: give --from-text FILE and/or --from-demos FILE"),
    (("--from-demos", "missing.json"), "error: missing.json: cannot read file: No such file or directory"),
    (("--from-demos", "{bad}"), "not valid JSON"),
    (("--from-demos", "{demos}", "--planner", "nope"), "error: unknown planner 'nope'"),
    (("--from-demos", "{demos}", "--sampler", "nope"), "error: unknown problem sampler 'nope'"),
])
def test_bad_input_exits_2_before_any_model_call(scripted, demos_file, tmp_path, args, message):
    model = scripted()
    bad = tmp_path / "bad.json"
    bad.write_text('{"demonstrations": [')
    args = [a.replace("{demos}", demos_file).replace("{bad}", str(bad)) for a in args]
    result = invoke(*args, "--model", "scripted")
    assert result.exit_code == 2
    assert message in result.stderr
    assert model.prompts == []


def test_unknown_model_exits_2(demos_file):
    result = invoke("--from-demos", demos_file, "--model", "no-such-model-xyz")
    assert result.exit_code == 2 and "no-such-model-xyz" in result.stderr

"""``sct domain induce`` end to end against ``sct serve`` over HTTP, reached through litellm.

An untrained tiny model writes no PDDL: the loop must still run, record each iteration's
parse error, feed it back with the paper's prompt, and give up at the bound with exit code 1.
"""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from sct_cli.main import cli
from sct_hf import build_tiny_model
from sct_hf.launch import launch_server
from sct_induce.checks import domain_text_of
from sct_induce.prompts import FEEDBACK_TEMPLATE

#: a model built and served in a child process for one test (about 10 s of CPU): CI runs it (make test-slow);
#: tests/test_induce.py drives the same loop with scripted models in the default run
pytestmark = pytest.mark.slow

DEMO = {
    "name": "fetch",
    "steps": [{"state": ["(at ball1 right)", "(robot-at left)"], "action": "(move left right)"},
              {"state": ["(at ball1 right)", "(robot-at right)"], "action": "(pick ball1 right)"}],
    "final_state": ["(carry ball1)", "(robot-at right)"],
}


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    corpus = ["(define (domain rooms) (:action move :parameters (?a ?b)))", json.dumps(DEMO), "pick move carry"]
    model_dir = build_tiny_model(tmp_path_factory.mktemp("induce") / "tiny", corpus, hidden_size=32, num_heads=2,
                                 max_position_embeddings=2048)
    process, url = launch_server(model_dir)
    yield url
    process.terminate()
    process.wait(timeout=10)


def test_an_untrained_model_gives_up_at_the_bound_with_its_parse_errors_recorded(server, tmp_path):
    demos = tmp_path / "demos.json"
    demos.write_text(json.dumps(DEMO))
    out = tmp_path / "out"
    result = CliRunner().invoke(cli, [
        "domain", "induce", "--from-demos", str(demos), "--model", f"openai/tiny@{server}",
        "--max-repairs", "1", "--max-tokens", "12", "--temperature", "0", "--out", str(out)])
    assert result.exit_code == 1, result.stderr
    assert "error: gave up after 1 repair(s): the domain of iteration 1 still fails 1 check(s); the first: [parse] " \
           "iteration-1.pddl:" in result.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["status"] == "gave-up" and report["model"] == "openai/tiny"
    first, second = report["iterations"]
    assert [e["kind"] for e in first["errors"]] == ["parse"] == [e["kind"] for e in second["errors"]]
    assert second["prompt_kind"] == "repair" and second["repairs"] == first["errors"][0]
    role = FEEDBACK_TEMPLATE.template.split("$domain")[0]
    assert second["prompt"].startswith(role) and first["errors"][0]["message"] in second["prompt"]
    assert first["domain"] == domain_text_of(first["reply"])
    assert not (out / "domain.pddl").exists()

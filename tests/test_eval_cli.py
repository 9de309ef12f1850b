"""``sct eval`` on the command line: outputs, bad input (exit 2), resume after SIGKILL."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from sct_sdk import Sct, SctError

from sct_cli.main import cli

from .test_eval_models import Oracle, ScriptedModel, final, mixed, scripted_sct

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def models():
    oracle = Oracle(Sct(), {"bw-classic": 8, "bw-align": 8})
    return {
        "good": ScriptedModel("good", oracle, lambda info, s: final(info.plan)),
        "mixed": ScriptedModel("mixed", oracle, mixed),
        "keyless": ScriptedModel("keyless", oracle, mixed,
                                 check_error=SctError("model 'keyless': set KEYLESS_API_KEY in the environment")),
    }


def invoke(sct: Sct, *args: str):
    return CliRunner().invoke(cli, list(args), obj=sct)


def test_eval_prints_json_and_writes_every_file(models, tmp_path: Path):
    sct = scripted_sct(*models.values())
    result = invoke(sct, "eval", "--model", "good", "--model", "mixed", "--suite", "bw-classic", "--suite", "bw-align",
                    "--n", "8", "--out", str(tmp_path), "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data["files"]) == {"results", "summary_json", "summary_csv", "success_by_bucket", "success_vs_tokens"}
    assert all(Path(p).is_file() for p in data["files"].values())
    assert data["suites"] == ["bw-classic", "bw-align"]
    assert [(r["label"], r["overall"]["n"], r["overall"]["successes"]) for r in data["runs"]] == [
        ("good", 16, 16), ("mixed", 16, 8)]  # mixed solves indices 0, 1 and 6, 7 of each suite
    assert "Planning success rate and progress score" in result.stderr and "BW" in result.stderr

    plain = invoke(sct, "eval", "--model", "good", "--suite", "bw-classic", "--n", "8", "--out", str(tmp_path))
    assert plain.exit_code == 0, plain.output
    assert plain.stdout.strip() == str(tmp_path / "summary.json")
    assert "8 records in" in plain.stderr and "(8 resumed)" in plain.stderr
    progress = [line.split(" ", 1)[1] for line in plain.stderr.splitlines() if line.startswith("[")]
    assert progress == ["good: started  0/8", "good  8/8  elapsed 0s", "good: done"]  # a log: plain lines


@pytest.mark.parametrize("args, message", [
    (["--model", "good", "--suite", "bw-nope"], "error: unknown suite 'bw-nope' (available: "),
    (["--model", "keyless", "--suite", "bw-classic"], "error: model 'keyless': set KEYLESS_API_KEY in the environment"),
    (["--model", "good", "--suite", "bw-classic", "--method", "majority-vote", "--k", "0"], "Invalid value for '--k'"),
])
def test_bad_input_is_one_line_and_exit_2(models, tmp_path: Path, args, message):
    result = invoke(scripted_sct(*models.values()), "eval", *args, "--out", str(tmp_path / "out"))
    assert result.exit_code == 2
    assert message in result.stderr
    if message.startswith("error:"):
        assert result.stderr.strip().count("\n") == 0
    assert not (tmp_path / "out" / "results.jsonl").exists()


def test_an_unresolvable_model_is_exit_2_before_work(tmp_path: Path):
    exe = Path(sys.executable).with_name("sct")
    env = {**os.environ, "SCT_DISABLE_PLUGINS": "litellm,hf"}
    proc = subprocess.run([str(exe), "eval", "--model", "nobody/knows", "--suite", "bw-classic", "--out",
                           str(tmp_path)], capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: no plugin resolves the model 'nobody/knows'")
    assert proc.stderr.count("\n") == 1 and not (tmp_path / "results.jsonl").exists()


def _records(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text().splitlines()]


def test_a_killed_run_resumes_with_the_same_results_and_no_duplicates(tmp_path: Path):
    """SIGKILL ``sct eval`` mid-run (24 tasks, 0.15 s each, 2 at a time), run it again, compare."""
    args = ["eval", "--model", "slow", "--suite", "bw-classic", "--n", "24", "--concurrency", "2", "--no-plot"]
    command = [sys.executable, "-m", "tests.test_eval_models"]
    killed, clean = tmp_path / "killed", tmp_path / "clean"
    proc = subprocess.Popen([*command, *args, "--out", str(killed)], cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    log = killed / "results.jsonl"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not log.exists() or len(log.read_bytes().splitlines()) < 5):
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    partial = len(log.read_bytes().splitlines())
    assert 5 <= partial < 24, partial

    for out in (killed, clean):
        done = subprocess.run([*command, *args, "--out", str(out), "--json"], cwd=REPO, capture_output=True,
                              text=True, timeout=120)
        assert done.returncode == 0, done.stderr
    resumed, fresh = _records(killed / "results.jsonl"), _records(clean / "results.jsonl")
    assert len(resumed) == 24 and len({r["id"] for r in resumed}) == 24

    def by_id(records):
        return {r["id"]: {k: v for k, v in r.items() if k != "latency_s"} for r in records}

    assert by_id(resumed) == by_id(fresh)
    assert json.loads((killed / "summary.json").read_text()) == json.loads((clean / "summary.json").read_text())

"""The ``sct`` CLI: exit codes, JSON keys, plan formats, and errors without tracebacks."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from sct_cli.main import cli

from .conftest import IPC_CORPUS

BLOCKS = IPC_CORPUS / "blocks"
DOMAIN = str(BLOCKS / "domain.pddl")
PROBLEM_6 = str(BLOCKS / "probBLOCKS-4-2.pddl")  # optimal plan: 6 steps
REFERENCE_6 = ["(unstack c b)", "(stack c d)", "(pick-up b)", "(stack b c)", "(pick-up a)", "(stack a b)"]


def run(*args: str, input: str | None = None):
    return CliRunner().invoke(cli, list(args), input=input)


def sct_process(*args: str) -> subprocess.CompletedProcess:
    """Run the real console script, to see exactly what a user sees."""
    exe = Path(sys.executable).with_name("sct")
    return subprocess.run([str(exe), *args], capture_output=True, text=True, timeout=120)


@pytest.fixture
def unsolvable(tmp_path: Path) -> str:
    path = tmp_path / "unsolvable.pddl"
    path.write_text(
        "(define (problem stuck) (:domain blocks) (:objects a b)"
        " (:init (ontable a) (ontable b) (clear a) (clear b) (handempty))"
        " (:goal (and (on a b) (on b a))))"
    )
    return str(path)


def test_solve_prints_an_ipc_plan_that_validates(tmp_path: Path):
    result = run("solve", DOMAIN, PROBLEM_6)
    assert result.exit_code == 0, result.output
    plan_lines = [line for line in result.stdout.splitlines() if line.startswith("(")]
    assert len(plan_lines) >= 6
    plan_file = tmp_path / "plan.txt"
    plan_file.write_text(result.stdout)
    checked = run("validate", DOMAIN, PROBLEM_6, str(plan_file))
    assert checked.exit_code == 0, checked.output
    assert "success" in checked.stdout


def test_solve_optimal_json_has_the_documented_keys():
    result = run("solve", DOMAIN, PROBLEM_6, "--optimal", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert {"status", "plan", "length", "time_s", "expanded"} <= set(data)
    assert data["status"] == "solved"
    assert data["length"] == 6 == len(data["plan"])


def test_solve_proves_unsolvable_with_exit_1(unsolvable: str):
    result = run("solve", DOMAIN, unsolvable, "--json")
    assert result.exit_code == 1, result.output
    assert json.loads(result.stdout)["status"] == "unsolvable"


def test_solve_times_out_with_exit_3(tmp_path: Path):
    blocks = [f"b{i}" for i in range(40)]
    init = " ".join(f"(on b{i} b{i + 1})" for i in range(39)) + " (ontable b39) (clear b0) (handempty)"
    goal = " ".join(f"(on b{i + 1} b{i})" for i in range(39))
    path = tmp_path / "big.pddl"
    path.write_text(f"(define (problem big) (:domain blocks) (:objects {' '.join(blocks)})"
                    f" (:init {init}) (:goal (and {goal})))")
    result = run("solve", DOMAIN, str(path), "--optimal", "--timeout", "0.2", "--json")
    assert result.exit_code == 3, result.output
    assert json.loads(result.stdout)["status"] == "timeout"


def test_validate_reports_the_first_failing_step_as_json(tmp_path: Path):
    plan = tmp_path / "bad.plan"
    plan.write_text("(unstack c b)\n(stack c d)\n(stack b c)\n")  # b is not held at step 3
    result = run("validate", DOMAIN, PROBLEM_6, str(plan), "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert {"valid", "goal_reached", "success", "steps", "first_failure", "progress_score", "goal_fraction"} <= set(data)
    assert data["valid"] is False and data["success"] is False
    failure = data["first_failure"]
    assert failure["index"] == 2
    assert failure["action"] == "(stack b c)"
    assert failure["unsatisfied"] == ["(holding b)"]
    assert {"index", "action", "reason", "unsatisfied"} <= set(failure)


def test_validate_reads_final_tags_and_list_format_from_stdin():
    listed = "[[unstack, c, b], [stack, c, d], [pick-up, b], [stack, b, c], [pick-up, a], [stack, a, b]]"
    text = f"I think <FINAL>[[pick-up, a]]</FINAL> ... no, better:\n<FINAL>{listed}</FINAL>"
    result = run("validate", DOMAIN, PROBLEM_6, "-", "--json", input=text)
    assert result.exit_code == 0, result.output
    assert json.loads(result.stdout)["success"] is True


def test_validate_goal_not_reached_exits_1(tmp_path: Path):
    plan = tmp_path / "short.plan"
    plan.write_text("\n".join(REFERENCE_6[:4]) + "\n")
    result = run("validate", DOMAIN, PROBLEM_6, str(plan), "--json")
    assert result.exit_code == 1
    data = json.loads(result.stdout)
    assert data["valid"] is True and data["goal_reached"] is False
    assert data["first_failure"] is None


def test_malformed_pddl_gives_location_and_exit_2_without_traceback(tmp_path: Path):
    broken = tmp_path / "broken.pddl"
    broken.write_text("(define (problem p) (:domain blocks)\n  (:objects a b)\n  (:init (ontable a)\n")
    proc = sct_process("solve", DOMAIN, str(broken))
    assert proc.returncode == 2
    assert f"{broken}:" in proc.stderr
    assert "Traceback" not in proc.stderr + proc.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["solve", DOMAIN, PROBLEM_6, "--planner", "nope"], "unknown planner 'nope'"),
        (["solve", DOMAIN, "/no/such/problem.pddl"], "cannot read file"),
        (["validate", DOMAIN, PROBLEM_6, "/no/such/plan"], "cannot read file"),
    ],
)
def test_bad_input_is_one_clear_line_and_exit_2(args, message):
    proc = sct_process(*args)
    assert proc.returncode == 2
    assert message in proc.stderr
    assert "Traceback" not in proc.stderr


def test_unreadable_plan_is_a_clear_error(tmp_path: Path):
    plan = tmp_path / "junk.plan"
    plan.write_text("this is not a plan\n")
    proc = sct_process("validate", DOMAIN, PROBLEM_6, str(plan))
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: ")
    assert "Traceback" not in proc.stderr


def test_plugins_json_lists_the_builtins_with_versions():
    result = run("plugins", "--json")
    assert result.exit_code == 0
    records = {r["name"]: r for r in json.loads(result.stdout)}
    assert {"pddl", "search", "validator", "fast-downward", "tools"} <= set(records)
    assert records["search"]["distribution"] == "sct"
    assert "sct_register_planners" in records["search"]["hooks"]
    assert "sct_parse_domain" in records["pddl"]["hooks"]


def test_conformance_logs_each_problem_once_and_resumes(tmp_path: Path):
    entries = [e for e in json.loads((IPC_CORPUS / "manifest.json").read_text()) if e["domain_name"] == "gripper"]
    corpus = tmp_path / "corpus"
    corpus.mkdir()
    (corpus / "manifest.json").write_text(json.dumps(
        [{**e, "domain": str(IPC_CORPUS / e["domain"]), "problem": str(IPC_CORPUS / e["problem"])} for e in entries]))
    log = tmp_path / "log.jsonl"
    first = run("conformance", str(corpus), "--out", str(log), "--json", "--timeout", "20")
    assert first.exit_code == 0, first.output
    summary = json.loads(first.stdout[first.stdout.index("{"):])
    assert summary["solved"] == summary["valid"] == 3
    lines = log.read_text().splitlines()
    assert len(lines) == 3
    log.write_text("\n".join(lines[:2]) + "\n" + lines[2][:10])  # a crash cut the last record short
    again = run("conformance", str(corpus), "--out", str(log), "--json")
    assert again.exit_code == 0, again.output
    ids = [json.loads(line)["id"] for line in log.read_text().splitlines()]
    assert sorted(ids) == sorted(str(IPC_CORPUS / e["problem"]) for e in entries)

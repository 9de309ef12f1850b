"""The robot experiment (issue 12, item 6) on the PyBullet executor: perceive, plan, execute, and
judge each trial on the simulator's true final state; results resume without loss or repeats."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

from sct_cli.main import cli
from sct_robot.experiment import run_experiment, success_table
from sct_sdk import Sct, create_plugin_manager, hookimpl
from sct_sdk.errors import SctError

ROOM_PLAN = resources.files("sct_robot").joinpath("scenes", "room.plan").read_text(encoding="utf-8")


class Planner:
    """A scripted planning model: it answers the paper's evaluation prompt with the Room's plan."""

    name = "scripted/planner"

    def __init__(self):
        self.prompts = []

    def chat(self, messages, **options):
        self.prompts.append(messages[-1]["content"])
        return {"choices": [{"message": {"role": "assistant", "content": f"Plan: <FINAL>{ROOM_PLAN}</FINAL>"}}]}


@pytest.fixture(scope="module")
def sct():
    planner = Planner()

    class Models:
        @hookimpl
        def sct_register_models(self, register):
            register(planner)

    return Sct(create_plugin_manager(plugins=[Models()]))


def test_rule_perception_trials_succeed_and_noisy_ones_are_judged_on_the_true_state(sct, tmp_path):
    records = run_experiment(sct, tmp_path, trials=2, scenes=["room", "lab"], perceptions=["rule", "noise:0.3"])
    assert [r["id"] for r in records] == [f"{s}/gbfs/{p}/{k}" for s in ("room", "lab") for p in ("rule", "noise:0.3")
                                          for k in (0, 1)]
    for record in records:
        if record["perception"] == "rule":
            assert record["success"] and record["outcome"] == "executed" and record["perception_errors"] == 0
            assert record["steps"] >= {"room": 13, "lab": 8}[record["scene"]]
        else:
            assert record["perception_errors"] > 0
            assert record["outcome"] == "executed" or not record["success"]
    table = success_table(records)
    assert table["rule"] == {("gbfs", "room"): (2, 2), ("gbfs", "lab"): (2, 2)}
    lines = (tmp_path / "results.jsonl").read_text().splitlines()
    assert len(lines) == 8 and {json.loads(line)["id"] for line in lines} == {r["id"] for r in records}


def test_the_experiment_resumes_without_losing_or_repeating_trials(sct, tmp_path):
    first = run_experiment(sct, tmp_path, trials=2, scenes=["lab"], perceptions=["rule"])
    log = tmp_path / "results.jsonl"
    kept = log.read_text().splitlines()
    log.write_text(kept[0] + "\n" + kept[1][: len(kept[1]) // 2])  # a crash in the middle of the second record
    again = run_experiment(sct, tmp_path, trials=3, scenes=["lab"], perceptions=["rule"])
    assert [r["id"] for r in again] == ["lab/gbfs/rule/0", "lab/gbfs/rule/1", "lab/gbfs/rule/2"]
    assert again[0] == first[0]
    lines = log.read_text().splitlines()
    assert sorted(json.loads(line)["id"] for line in lines) == sorted(r["id"] for r in again)


def test_a_model_plans_from_the_papers_prompt_with_the_perceived_state(sct, tmp_path):
    records = run_experiment(sct, tmp_path, trials=1, scenes=["room"], planners=["scripted/planner"],
                             perceptions=["rule"])
    assert records[0]["success"] and records[0]["steps"] == 13
    prompt = sct.models.get("scripted/planner").prompts[-1]
    assert "[beside, red_box, green_box]" in prompt and "[closed, drawer]" in prompt


def test_replanning_perceives_again_after_a_mismatch(sct, tmp_path):
    open_loop = run_experiment(sct, tmp_path / "a", trials=6, scenes=["lab"], perceptions=["noise:0.1"])
    closed_loop = run_experiment(sct, tmp_path / "b", trials=6, scenes=["lab"], perceptions=["noise:0.1"], replan=3)
    assert all(r["replans"] == 0 for r in open_loop)
    stopped = [r for r in open_loop if r["outcome"].startswith("stopped")]
    assert stopped, [r["outcome"] for r in open_loop]
    assert any(r["replans"] > 0 for r in closed_loop)
    assert all(r["replans"] <= 3 for r in closed_loop)
    assert sum(r["success"] for r in closed_loop) >= sum(r["success"] for r in open_loop)


def test_bad_experiment_options_are_named(sct, tmp_path):
    with pytest.raises(SctError, match="unknown experiment scene 'kitchen' \\(scenes: room, lab\\)"):
        run_experiment(sct, tmp_path, scenes=["kitchen"])
    with pytest.raises(SctError, match="perception 'vlm:': write rule, noise:P"):
        run_experiment(sct, tmp_path, perceptions=["vlm:"])
    with pytest.raises(SctError, match="trials: 0 \\(at least 1\\)"):
        run_experiment(sct, tmp_path, trials=0)


def test_sct_robot_experiment_prints_the_papers_table(tmp_path):
    result = CliRunner().invoke(cli, ["robot", "experiment", "--trials", "1", "--scenes", "lab",
                                      "--perception", "rule", "--perception", "noise:0.2", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    rows = [line for line in result.stdout.splitlines() if line.startswith("│")]
    assert rows[0].split("│")[1].strip() == "rule" and "1.00 (1/1)" in rows[0]
    assert rows[1].split("│")[1].strip() == "noise:0.2"
    assert Path(tmp_path, "results.jsonl").is_file() and "2 trials in" in result.stderr


def test_the_execute_plan_tool_runs_on_pybullet_and_names_a_refused_step(sct):
    task = sct.load_task(Path(str(resources.files("sct_robot").joinpath("domains", "tabletop.pddl"))),
                         Path(str(resources.files("sct_robot").joinpath("scenes", "room.pddl"))))
    domain, problem = sct.write_domain(task.domain), sct.write_problem(task.problem, task.domain)
    tool = sct.tools.get("execute_plan")
    done = tool.invoke({"domain": domain, "problem": problem, "backend": "pybullet",
                        "actions": ["(open drawer robot)", "(pick-up mouse table robot)"]})
    assert done.ok and done.value["ok"] and done.value["completed"] == 2
    assert "(holding mouse robot)" in done.value["data"]["final_state"] and "world" not in done.value["data"]
    refused = tool.invoke({"domain": domain, "problem": problem, "backend": "pybullet",
                           "actions": ["(pick-up red_box table robot)"]})
    error = json.loads(refused.text())["error"]
    assert not refused.ok and error["kind"] == "skill"
    assert error["message"].startswith("step 1 (pick-up red_box table robot): precondition of")

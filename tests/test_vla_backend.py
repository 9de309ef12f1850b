"""The ``vla`` robot backend against a waypoint-following policy server in a child process: a plan
run to the goal with perception after every chunk, bad chunks refused with nothing moved, the
server's error, a lost connection and silence naming the step, a chunk budget spent, the CLI."""

from __future__ import annotations

import json
import multiprocessing as mp
import re
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from sct_pddl import parse_problem
from sct_pybullet import Cell
from sct_robot import Scene, SkillError, plan_motions
from sct_vla import PolicyError

from sct_sdk import Sct, Task
from sct_sdk.errors import SctError
from sct_sdk.suites import domain_text

from .test_vla import METADATA, serve_openpi

#: the waypoint policy's step along a line (m), under the default limit of 0.05 m a row
STEP_M = 0.04
#: rows of the waypoint policy's chunks
ROWS = 10
PLAN = "(pick-up b1 t1 r0)\n(stack b1 b2 r0)"
PICK, STACK = PLAN.splitlines()
#: per scenario (the URL's path): the plan it follows, and the fault at a step
SCENARIOS = {"two": ("two", {}), "nan": ("two", {PICK: "nan"}), "low": ("two", {PICK: "low"}),
             "turn": ("two", {PICK: "turn"}), "far": ("two", {PICK: "far"}), "error": ("two", {STACK: "error"}),
             "close": ("two", {STACK: "close"}), "sleep": ("two", {PICK: "sleep"}), "idle": ("two", {STACK: "idle"}),
             "tower": ("tower", {})}


def _fault_chunk(kind: str, tcp: np.ndarray, gripper: float) -> np.ndarray:
    rows = np.zeros((ROWS, 7), dtype=np.float32)
    rows[:, 6] = gripper
    if kind == "nan":
        rows[3, 2] = np.nan
    elif kind == "low":  # 4 cm down a row: through the floor within the chunk
        rows[:, 2] = -0.04
    elif kind == "turn":
        rows[2, 5] = 0.2
    elif kind == "far":  # along +x to the workspace's edge, beyond the arm's reach
        rows = np.zeros((30, 7), dtype=np.float32)
        rows[:, 6], rows[:, 0] = gripper, (0.84 - tcp[0]) / 30
    elif kind == "error":
        raise ValueError("policy exploded")
    elif kind == "sleep":
        time.sleep(3)
    return rows  # idle: stand still, the gripper as it is


class WaypointPolicy:
    """Follows the plan's waypoints (``[step, action, kind, xyz]`` in order) from the TCP it is
    told: a chunk of ``ROWS`` rows toward the next waypoints up to the end of the step in the
    prompt (what an earlier step left undone first), the gripper closing at a grip, opening at a
    release; a prompt for a step already done (or unknown) is answered by standing still."""

    def __init__(self, waypoints: list, faults: dict[str, str]) -> None:
        self.waypoints, self.faults, self.cursor = waypoints, faults, 0

    def __call__(self, observation: dict) -> dict:
        prompt, tcp = observation["prompt"], np.asarray(observation["observation/tcp"], dtype=np.float64)
        gripper = float(observation["observation/state"][6])
        if prompt in self.faults:
            return {"actions": _fault_chunk(self.faults[prompt], tcp, gripper)}
        current = self.waypoints[min(self.cursor, len(self.waypoints) - 1)][0]
        steps = [step for step, action, _, _ in self.waypoints if action == prompt and step >= current]
        end = max((i for i, (step, *_) in enumerate(self.waypoints) if steps and step == steps[0]), default=-1)
        here, rows = tcp, []
        while self.cursor <= end and len(rows) < ROWS:
            _, _, kind, xyz = self.waypoints[self.cursor]
            if kind == "move":
                gap = np.asarray(xyz) - here
                distance = float(np.linalg.norm(gap))
                if distance <= 1e-3:
                    self.cursor += 1
                    continue
                step = gap * min(1.0, STEP_M / distance)
                rows.append([*step, 0, 0, 0, gripper])
                here = here + step
            else:
                gripper = 1.0 if kind == "grip" else 0.0
                rows.append([0, 0, 0, 0, 0, 0, gripper])
                self.cursor += 1
        return {"actions": np.array(rows or [[0, 0, 0, 0, 0, 0, gripper]], dtype=np.float32)}


def _serve(ready, waypoints: dict[str, list]) -> None:
    """openpi's server protocol (tests/test_vla.py), a ``WaypointPolicy`` per connection on the
    plan's ``waypoints`` with the faults of the scenario its URL's path names; ``close`` closes
    without a reply."""

    def answerer(path: str):
        plan, faults = SCENARIOS[path.strip("/")]
        policy = WaypointPolicy(waypoints[plan], faults)
        return lambda observation: None if faults.get(observation["prompt"]) == "close" else policy(observation)

    serve_openpi(ready, answerer)


SCT = Sct()
BLOCKS = SCT.parse_domain(domain_text(SCT, "blocksworld.pddl"))
PROBLEM = """(define (problem p) (:domain blocksworld) (:objects b1 b2 t1 r0)
    (:init (obj b1) (obj b2) (table t1) (robot r0) (hand_free r0) (on-table b1 t1) (on-table b2 t1)
           (top b1) (top b2)) (:goal (and (above b1 b2))))"""
TWO = Task(BLOCKS, parse_problem(PROBLEM, BLOCKS))
TOWER = Task(BLOCKS, SCT.suites.get("bw-classic").task(0).task.problem)  # 4 blocks, a 6-step plan
TOWER_PLAN = "\n".join(map(str, SCT.solve(TOWER, planner="gbfs").plan.steps))
FAST = {"image_size": (64, 48)}


def _waypoints(task: Task, plan: str) -> list:
    motions = plan_motions(task, SCT.parse_plan(plan, task), Scene.for_task(task))
    return [[m.index, m.action, p.kind, list(p.xyz) if p.xyz else None] for m in motions for p in m.waypoints]


@pytest.fixture(scope="module")
def server():
    """The policy server's base URL; the plans' waypoints are computed here, with ``plan_motions``."""
    waypoints = {"two": _waypoints(TWO, PLAN), "tower": _waypoints(TOWER, TOWER_PLAN)}
    context = mp.get_context("spawn")
    parent, child = context.Pipe(duplex=False)
    process = context.Process(target=_serve, args=(child, waypoints), daemon=True)
    process.start()
    assert parent.poll(60), "the policy server did not start"
    yield f"ws://127.0.0.1:{parent.recv()}"
    process.kill()
    process.join()


def _execute(url: str, plan: str = PLAN, task: Task = TWO, **options):
    return SCT.robot_backends.get("vla").execute(task, SCT.parse_plan(plan, task), url=url, **{**FAST, **options})


def test_a_six_step_plan_builds_the_tower(server):
    report = _execute(f"{server}/tower", TOWER_PLAN, TOWER)
    assert report.ok and report.completed == report.total == 6, report.message
    assert all(str(atom) in report.data["final_state"] for atom in TOWER.problem.goal.positive)
    assert len(report.data["chunks"]) == 6 and all(1 <= n < 8 for n in report.data["chunks"])


def test_a_plan_runs_to_the_goal_with_perception_after_every_chunk(server, tmp_path):
    report = _execute(f"{server}/two", record=tmp_path / "rec", video="gif")
    assert report.ok and report.completed == report.total == 2, report.message
    assert "(above b1 b2)" in report.data["final_state"] and "(hand_free r0)" in report.data["final_state"]
    assert report.data["world"].held is None and report.data["policy"] == METADATA
    assert len(report.data["chunks"]) == 2 and all(1 <= n < 8 for n in report.data["chunks"])
    assert [s["step"] for s in report.data["steps"]] == [1, 2] and "mismatch" not in report.data
    frames = sorted(str(p) for p in (tmp_path / "rec").glob("frame_*.png"))
    assert frames == report.data["frames"] and len(frames) > 5 and report.data["video"].endswith("run.gif")


def test_without_perception_every_step_spends_its_budget(server):
    report = _execute(f"{server}/two", perceive=False, chunk_budget=5)
    assert report.ok and report.data["chunks"] == [5, 5], report.message
    assert "(above b1 b2)" in report.data["final_state"]


@pytest.mark.parametrize("scenario, error", [
    ("nan", r"chunk 1 refused, nothing of it moved: action chunk row 3, dz: nan is not a finite number"),
    ("low", r"chunk 1 refused, nothing of it moved: action chunk row \d: the target leaves the workspace \(z -0\.\d+"),
    ("turn", (r"action chunk row 2, drz: a turn of 0\.200 rad; this executor keeps the tool pointing down "
              r"\(tolerance 0\.05 rad\)")),
    ("far", r"action chunk row \d+: the target \(0\.\d+, .*\) is unreachable: no IK solution with the tool down"),
])
def test_a_bad_chunk_is_refused_with_nothing_moved(server, scenario, error):
    cell = Cell(TWO, Scene.for_task(TWO))
    try:
        joints, poses, steps = cell.sim.arm.joint_values(), cell.sim.poses(), cell.sim.steps
        report = _execute(f"{server}/{scenario}", cell=cell)
        assert np.array_equal(cell.sim.arm.joint_values(), joints)
        assert cell.sim.poses() == poses and cell.sim.steps == steps
    finally:
        cell.close()
    assert not report.ok and report.completed == 0 and report.total == 2
    assert report.message.startswith("step 1 (pick-up b1 t1 r0): ")
    assert report.data["failure"]["step"] == 1 and report.data["failure"]["chunk"] == 1
    assert report.data["chunks"] == [0]
    assert re.search(error, report.message), report.message


@pytest.mark.parametrize("scenario, options, step, error", [
    ("error", {}, 2, r"policy server at ws://127\.0\.0\.1:\d+/error failed: ValueError: policy exploded$"),
    ("close", {}, 2, r"policy server at ws://127\.0\.0\.1:\d+/close closed the connection \(code 1000\)$"),
    ("sleep", {"timeout_s": 0.3}, 1, r"nothing within 0\.3 s \(waiting for the reply to an observation\)$"),
])
def test_the_servers_error_a_lost_connection_and_silence_stop_the_run_naming_the_step(server, scenario, options,
                                                                                       step, error):
    report = _execute(f"{server}/{scenario}", **options)
    action = PLAN.splitlines()[step - 1]
    assert not report.ok and report.completed == step - 1
    assert report.message.startswith(f"step {step} {action}: policy server at ")
    assert report.data["failure"]["step"] == step
    assert re.search(error, report.message), report.message


def test_a_spent_chunk_budget_names_the_step_and_what_is_missing(server):
    report = _execute(f"{server}/idle", chunk_budget=2)
    assert not report.ok and report.completed == 1 and report.data["chunks"][1] == 2
    mismatch = report.data["mismatch"]
    assert mismatch["step"] == 2 and mismatch["action"] == STACK
    assert mismatch["missing"] == ["(above b1 b2)", "(hand_free r0)"]
    assert mismatch["unexpected"] == ["(holding b1 r0)", "(top b2)"]
    assert report.message.startswith("step 2 (stack b1 b2 r0): the predicted state was not perceived after 2 "
                                     "chunks (missing (above b1 b2)")


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def test_bad_plans_and_options_are_refused_before_connecting():
    nowhere = f"ws://127.0.0.1:{_free_port()}"
    with pytest.raises(SkillError, match=r"step 2 \(stack b1 b7 r0\): argument 2 of 'stack': unknown object 'b7'"):
        _execute(nowhere, "(pick-up b1 t1 r0)\n(stack b1 b7 r0)")
    with pytest.raises(SctError, match="takes no option 'speed'"):
        _execute(nowhere, speed=1)
    with pytest.raises(SctError, match=r"chunk_budget 0: give an integer of at least 1"):
        _execute(nowhere, chunk_budget=0)
    with pytest.raises(SctError, match=r"drives a 6-joint arm \(the policy's state is 6 joints and the gripper\): "
                                       r"panda has 7"):
        _execute(nowhere, arm="panda")
    with pytest.raises(SctError, match=r"needs the policy server's address: url=ws://HOST:PORT"):
        _execute("")
    with pytest.raises(PolicyError, match=rf"cannot reach the policy server at {nowhere}"):
        _execute(nowhere, connect_timeout_s=0.2)
    dry = _execute(nowhere, dry_run=True)
    assert dry.ok and dry.completed == 0 and "step 1 (pick-up b1 t1 r0): grip b1" in dry.data["motions"]


def test_the_plugin_loads_no_numpy_or_simulator():
    code = ("import sys; from sct_sdk import Sct; Sct().robot_backends.get('vla'); "
            "print(sorted(m for m in ('pybullet', 'numpy', 'websockets') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_cli_executes_with_the_vla_backend(server, tmp_path):
    sct = str(Path(sys.executable).parent / "sct")
    domain, problem, good, bad = (tmp_path / n for n in ("d.pddl", "p.pddl", "good.plan", "bad.plan"))
    domain.write_text(domain_text(SCT, "blocksworld.pddl"), encoding="utf-8")
    problem.write_text(PROBLEM, encoding="utf-8")
    good.write_text(PLAN + "\n", encoding="utf-8")
    bad.write_text("(pick-up b1 t1 r0)\n(stack b1 b7 r0)\n", encoding="utf-8")

    def run(plan: Path, scenario: str, *extra: str) -> subprocess.CompletedProcess:
        return subprocess.run([sct, "robot", "execute", str(domain), str(problem), str(plan), "--backend", "vla",
                               "--option", f"url={server}/{scenario}", "--option", "image_size=[64, 48]", *extra],
                              check=False, capture_output=True, text=True)

    done = run(good, "two", "--json")
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["ok"] and summary["completed"] == 2 and len(summary["data"]["chunks"]) == 2 and done.stderr == ""
    stopped = run(good, "close")
    assert stopped.returncode == 1, stopped.stderr
    assert stopped.stdout.startswith("stopped: 1/2 steps - step 2 (stack b1 b2 r0): policy server at ")
    refused = run(bad, "two")
    assert refused.returncode == 2 and refused.stdout == ""
    assert refused.stderr.splitlines() == ["error: step 2 (stack b1 b7 r0): argument 2 of 'stack': unknown object 'b7'"]

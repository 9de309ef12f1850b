"""The ``pybullet`` robot backend: the UR5e URDF against UR's kinematics, IK, grasps, recording,
plans executed with perception after every step, bad plans refused before anything moves."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pybullet  # the robot extra, installed by the README's commands: these tests never skip
import pytest
from pybullet_utils.bullet_client import BulletClient
from sct_pddl import parse_problem
from sct_pybullet import (
    TOOL_DOWN,
    Box,
    Camera,
    Cell,
    Panda,
    ReachError,
    Recorder,
    Sim,
    UR5e,
)
from sct_pybullet.urdf import TCP_OFFSET
from sct_robot import Scene, SkillError, StepMotion, Waypoint
from ur_analytic_ik import ur5e

from sct_sdk import Sct, Task
from sct_sdk.errors import SctError
from sct_sdk.suites import domain_text


@pytest.fixture
def client():
    c = BulletClient(pybullet.DIRECT)
    yield c
    c.disconnect()


def _tcp_pose(arm, q):
    arm.set_joints(q)
    state = arm.client.getLinkState(arm.body, arm.tcp_link, computeForwardKinematics=True)
    return np.array(state[4]), np.array(arm.client.getMatrixFromQuaternion(state[5])).reshape(3, 3)


def test_the_urdf_has_the_kinematics_of_ur_analytic_ik(client):
    """pybullet's forward kinematics of the URDF = UR's DH kinematics, at random joints."""
    arm = UR5e(client)
    tcp = np.eye(4)
    tcp[2, 3] = TCP_OFFSET
    rng = np.random.default_rng(0)
    for q in rng.uniform(-np.pi, np.pi, (200, 6)):
        xyz, rotation = _tcp_pose(arm, q)
        expected = ur5e.forward_kinematics_with_tcp(*q, tcp)
        assert np.linalg.norm(xyz - expected[:3, 3]) < 1e-3
        assert np.abs(rotation - expected[:3, :3]).max() < 1e-4


@pytest.mark.parametrize("arm_type", [UR5e, Panda])
def test_ik_solutions_reach_their_targets_tool_down(client, arm_type):
    arm = arm_type(client)
    rng = np.random.default_rng(1)
    seed = arm.HOME_SEED
    for target in rng.uniform((0.3, -0.3, 0.05), (0.6, 0.3, 0.4), (20, 3)):
        q = arm.solve(target, seed)
        assert q is not None
        xyz, rotation = _tcp_pose(arm, q)
        assert np.linalg.norm(xyz - target) < 1e-3
        assert np.abs(rotation - arm.rotation).max() < 1e-3
        assert np.abs(rotation[:, 2] - (0, 0, -1)).max() < 1e-3  # the tool points down


def test_ik_refuses_a_pose_out_of_reach(client):
    arm = UR5e(client)
    assert arm.solve((1.5, 0.0, 0.2), arm.HOME_SEED) is None
    assert np.array_equal(arm.rotation, TOOL_DOWN)


def _cell() -> Sim:
    sim = Sim()
    sim.add_box(Box("table", (0.5, 0.0, 0.01), (0.4, 0.8, 0.02), movable=False))
    sim.add_box(Box("red", (0.45, -0.15, 0.04), (0.04, 0.04, 0.04), (1, 0, 0, 1)))
    sim.add_box(Box("blue", (0.45, 0.15, 0.04), (0.04, 0.04, 0.04), (0, 0, 1, 1)))
    sim.home((0.4, 0.0, 0.3))
    sim.step(30)
    return sim


def _move(sim: Sim, points, each=None):
    q, here = sim.arm.joint_values(), sim.arm.tcp()
    for point in points:
        path = sim.line(q, here, point)
        sim.follow(path, each)
        q, here = path[-1], point


def test_a_grasp_carries_a_box_and_a_release_leaves_it_where_placed():
    sim = _cell()
    try:
        _move(sim, [(0.45, -0.15, 0.2), (0.45, -0.15, 0.04)])
        sim.grip("red")
        sim.step(30)
        _move(sim, [(0.45, -0.15, 0.2), (0.45, 0.15, 0.2), (0.45, 0.15, 0.082)])
        sim.step(30)
        sim.release()
        sim.step(60)
        _move(sim, [(0.45, 0.15, 0.25)])
        red, blue = np.array(sim.poses()["red"]), np.array(sim.poses()["blue"])
        assert np.linalg.norm(red - (0.45, 0.15, 0.08)) < 0.005  # on the blue box
        assert np.linalg.norm(blue - (0.45, 0.15, 0.04)) < 0.002
        assert sim.held is None
    finally:
        sim.close()


def test_a_line_out_of_reach_is_refused_with_nothing_moved():
    sim = _cell()
    try:
        before = sim.arm.joint_values()
        with pytest.raises(ReachError, match="unreachable"):
            sim.line(before, sim.arm.tcp(), (1.4, 0.0, 0.1))
        assert np.array_equal(sim.arm.joint_values(), before)
    finally:
        sim.close()


@pytest.mark.parametrize("video", ["mp4", "gif"])
def test_recording_writes_png_frames_and_a_video(tmp_path, video):
    sim = _cell()
    try:
        camera = Camera(sim.client, (160, 120))
        recorder = Recorder(tmp_path / "rec", video)
        _move(sim, [(0.45, -0.15, 0.2)], lambda: recorder.add(camera.frame()))
        path = recorder.finish()
    finally:
        sim.close()
    frames = sorted((tmp_path / "rec").glob("frame_*.png"))
    assert len(frames) == len(recorder.frames) > 10
    assert path == tmp_path / "rec" / f"run.{video}" and path.stat().st_size > 1000
    from PIL import Image

    assert Image.open(frames[0]).size == (160, 120)
    with pytest.raises(SctError, match="already holds a recording"):
        Recorder(tmp_path / "rec", video)


# -- the backend -------------------------------------------------------------------------------

SCT = Sct()
BLOCKS = SCT.parse_domain(domain_text(SCT, "blocksworld.pddl"))


def blocks_task(init: str, goal: str, objects: str = "b1 b2 b3 t1 r0") -> Task:
    blocks = [o for o in objects.split() if o.startswith("b")]
    types = " ".join(f"(obj {b})" for b in blocks)
    return Task(BLOCKS, parse_problem(f"""(define (problem p) (:domain blocksworld) (:objects {objects})
        (:init {types} (table t1) (robot r0) (hand_free r0) {init}) (:goal (and {goal})))""", BLOCKS))


TWO = blocks_task("(on-table b1 t1) (on-table b2 t1) (top b1) (top b2)", "(above b1 b2)", "b1 b2 t1 r0")
TABLETOP = SCT.domain_sources.get("tabletop").load_domain()
ROOM = Task(TABLETOP, parse_problem("""(define (problem room) (:domain tabletop)
    (:objects table drawer robot red_box green_box pink_cup)
    (:init (table table) (container drawer) (robot robot) (obj red_box) (obj green_box) (obj pink_cup)
     (above red_box drawer) (top red_box) (nothing_beside red_box) (closed drawer) (hand_free robot)
     (on-table green_box table) (top green_box) (nothing_beside green_box)
     (on-table pink_cup table) (top pink_cup) (nothing_beside pink_cup))
    (:goal (and (above red_box green_box) (above pink_cup drawer) (closed drawer))))""", TABLETOP))


def _backend():
    return SCT.robot_backends.get("pybullet")


def _goal_met(task: Task, report) -> bool:
    return all(str(atom) in report.data["final_state"] for atom in task.problem.goal.positive)


def test_a_blocksworld_plan_runs_with_perception_after_every_step():
    problem = SCT.suites.get("bw-classic").task(0).task.problem
    task = Task(BLOCKS, problem)
    plan = SCT.solve(task, planner="gbfs").plan
    report = _backend().execute(task, plan)
    assert report.ok and report.completed == report.total == len(plan.steps) == 6, report.message
    assert [t["step"] for t in report.data["steps"]] == [1, 2, 3, 4, 5, 6]
    assert all(t["perception_s"] >= 0 for t in report.data["steps"])
    assert _goal_met(task, report) and "mismatch" not in report.data


def test_a_drawer_opens_with_its_contents_and_closes_again():
    plan = SCT.solve(ROOM, planner="gbfs").plan
    assert str(plan.steps[0]) == "(open drawer robot)"
    report = _backend().execute(ROOM, plan)
    assert report.ok and report.completed == len(plan.steps), report.message
    assert _goal_met(ROOM, report)


def test_the_perception_backend_reads_the_initial_scene_from_the_simulator():
    assert SCT.perception_backends.get("pybullet").perceive(ROOM) == ROOM.problem.init
    assert SCT.perception_backends.get("pybullet").perceive(TWO) == TWO.problem.init


def test_a_body_moved_away_before_its_grasp_is_a_mismatch():
    """Someone moves b1 after the plan was made: the gripper closes on air where b1 stood, and
    the perception after the pick says so."""
    cell = Cell(TWO, Scene.for_task(TWO))
    try:
        x, y, z = cell.world.poses["b1"]
        cell.sim.client.resetBasePositionAndOrientation(cell.sim.bodies["b1"], (x + 0.08, y, z), (0, 0, 0, 1))
        cell.sim.step(30)
        plan = SCT.parse_plan("(pick-up b1 t1 r0)\n(stack b1 b2 r0)", TWO)
        report = _backend().execute(TWO, plan, cell=cell)
    finally:
        cell.close()
    assert not report.ok and report.completed == 0 and report.total == 2
    assert report.data["mismatch"] == {"step": 1, "action": "(pick-up b1 t1 r0)",
                                       "missing": ["(holding b1 r0)"], "unexpected": ["(hand_free r0)", "(on-table b1 t1)"]}
    assert report.message.startswith("step 1 (pick-up b1 t1 r0): the perceived state differs")
    assert len(report.data["steps"]) == 1


def test_without_perception_the_same_run_goes_on_and_the_final_state_tells():
    cell = Cell(TWO, Scene.for_task(TWO))
    try:
        x, y, z = cell.world.poses["b1"]
        cell.sim.client.resetBasePositionAndOrientation(cell.sim.bodies["b1"], (x + 0.08, y, z), (0, 0, 0, 1))
        report = _backend().execute(TWO, SCT.parse_plan("(pick-up b1 t1 r0)\n(stack b1 b2 r0)", TWO),
                                    cell=cell, perceive=False)
    finally:
        cell.close()
    assert report.ok and report.completed == 2 and "perception_s" not in report.data["steps"][0]
    assert not _goal_met(TWO, report)


SCENES = {
    "near": '[bodies.t1]\nrole = "fixture"\nxyz = [0.06, 0.0, 0.01]\nsize = [0.1, 0.2, 0.02]\n',
    "low": '[workspace]\nlow = [-0.2, -0.7, 0.0]\nhigh = [0.85, 0.7, 0.1]\n',
}


@pytest.mark.parametrize("scene, plan, error", [
    (None, "(pick-up b1 t1 r0)\n(stack b1 b9 r0)", r"step 2 \(stack b1 b9 r0\): .*unknown object 'b9'"),
    (None, "(pick-up b1 t1 r0)\n(stack b2 b1 r0)", r"step 2 \(stack b2 b1 r0\): "),
    ("near", "(pick-up b1 t1 r0)", r"step 1 \(pick-up b1 t1 r0\): the target .* has no inverse-kinematics solution"),
    ("low", "(pick-up b1 t1 r0)", r"step 1 \(pick-up b1 t1 r0\): the target .* is outside the workspace"),
])
def test_a_bad_plan_is_refused_naming_the_step_with_nothing_moved(tmp_path, scene, plan, error):
    path = None
    if scene is not None:
        path = tmp_path / f"{scene}.toml"
        path.write_text(SCENES[scene], encoding="utf-8")
    cell = Cell(TWO, Scene.for_task(TWO, path))
    try:
        joints, poses, steps = cell.sim.arm.joint_values(), cell.sim.poses(), cell.sim.steps
        with pytest.raises(SkillError, match=error) as caught:
            _backend().execute(TWO, SCT.parse_plan(plan, TWO), cell=cell)
        assert "\n" not in str(caught.value)
        assert np.array_equal(cell.sim.arm.joint_values(), joints)
        assert cell.sim.poses() == poses and cell.sim.steps == steps
    finally:
        cell.close()


def test_a_line_the_arm_cannot_follow_is_refused_naming_the_step():
    """Both ends within reach, the line between them through the singular column above the base."""
    cell = Cell(TWO, Scene.for_task(TWO))
    try:
        joints = cell.sim.arm.joint_values()
        motion = StepMotion(1, "(pick-up b1 t1 r0)", (Waypoint("move", (0.3, 0.0, 0.3)),
                                                      Waypoint("move", (-0.3, 0.0, 0.2))), frozenset(), cell.world)
        with pytest.raises(SkillError, match=r"step 1 \(pick-up b1 t1 r0\): the move to \(.*\) is unreachable"):
            cell.segments([motion])
        assert np.array_equal(cell.sim.arm.joint_values(), joints)
    finally:
        cell.close()


def test_a_level_travel_move_across_the_base_goes_around_it():
    cell = Cell(TWO, Scene.for_task(TWO))
    try:
        x, y, z = cell.world.tcp
        assert math.hypot(x, y) > 0.25
        motion = StepMotion(1, "(pick-up b1 t1 r0)", (Waypoint("move", (-0.3, 0.05, z)),), frozenset(), cell.world)
        [pieces] = cell.segments([motion])
        tcp = []
        for piece in pieces:
            cell.sim.follow(piece.path, lambda: tcp.append(cell.sim.arm.tcp()))
        tcp = np.array(tcp)
        assert np.linalg.norm(tcp[-1] - (-0.3, 0.05, z)) < 1e-3
        assert np.abs(tcp[:, 2] - z).max() < 1e-3  # level all the way
        assert np.hypot(tcp[:, 0], tcp[:, 1]).min() > 0.29  # never over the base
    finally:
        cell.close()


def test_a_recorded_run_writes_png_frames_and_a_video(tmp_path):
    plan = SCT.parse_plan("(pick-up b1 t1 r0)\n(stack b1 b2 r0)", TWO)
    report = _backend().execute(TWO, plan, record=tmp_path / "rec", video="gif", frame_size=(96, 72), frame_every=12)
    assert report.ok
    frames = sorted(str(p) for p in (tmp_path / "rec").glob("frame_*.png"))
    assert frames == report.data["frames"] and len(frames) > 10
    assert report.data["video"] == str(tmp_path / "rec" / "run.gif")
    from PIL import Image

    assert Image.open(report.data["video"]).n_frames == len(frames)


def test_options_are_checked():
    with pytest.raises(SctError, match="takes no option 'speed'"):
        _backend().execute(TWO, SCT.parse_plan("(pick-up b1 t1 r0)", TWO), speed=2)
    with pytest.raises(SctError, match="unknown arm 'kuka'"):
        _backend().execute(TWO, SCT.parse_plan("(pick-up b1 t1 r0)", TWO), arm="kuka")


def test_the_plugin_loads_no_simulator_and_a_missing_extra_names_the_install(monkeypatch):
    code = ("import sys; from sct_sdk import Sct; s = Sct(); s.robot_backends.get('pybullet'); "
            "s.perception_backends.get('pybullet'); print(sorted(m for m in ('pybullet', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    monkeypatch.setitem(sys.modules, "pybullet", None)
    with pytest.raises(SctError, match=r"needs pybullet: pip install 'sct\[robot\]'"):
        Sim()


def test_the_panda_runs_a_blocksworld_plan():
    plan = SCT.parse_plan("(pick-up b1 t1 r0)\n(stack b1 b2 r0)", TWO)
    report = _backend().execute(TWO, plan, arm="panda")
    assert report.ok and report.completed == 2, report.message
    assert _goal_met(TWO, report)


def test_straight_lines_across_the_workspace_stay_on_one_ik_branch():
    """From the home posture, random lines within 0.8 m of the base are followed without a jump
    (the IK's nearest solution is taken with whole turns unwrapped)."""
    sim = Sim()
    try:
        sim.home((0.3, 0.0, 0.3))
        home = sim.arm.joint_values()
        rng = np.random.default_rng(0)
        lines = [(a, b) for a, b in rng.uniform((0.15, -0.55, 0.02), (0.75, 0.55, 0.4), (60, 2, 3))
                 if np.linalg.norm(a) <= 0.8 and np.linalg.norm(b) <= 0.8]
        for a, b in lines:
            first = sim.line(home, (0.3, 0.0, 0.3), a)
            sim.line(first[-1], a, b)
        assert len(lines) > 40
    finally:
        sim.close()


def test_a_dry_run_checks_and_lists_every_motion_and_moves_nothing():
    plan = SCT.parse_plan("(pick-up b1 t1 r0)\n(stack b1 b2 r0)", TWO)
    report = _backend().execute(TWO, plan, dry_run=True)
    assert report.ok and report.completed == 0 and report.total == 2 and report.data["dry_run"]
    assert report.data["motions"][0].startswith("step 1 (pick-up b1 t1 r0): move to (")
    assert "step 1 (pick-up b1 t1 r0): grip b1" in report.data["motions"]
    with pytest.raises(SkillError, match="step 1"):
        _backend().execute(TWO, SCT.parse_plan("(pick-up b1 t1 r0)", TWO), dry_run=True, scene=_scene_file("low"))


def _scene_file(name: str) -> Path:
    path = Path(tempfile.mkdtemp()) / f"{name}.toml"
    path.write_text(SCENES[name], encoding="utf-8")
    return path


def test_a_run_goes_on_from_the_world_the_last_one_left():
    """The experiment's loop: execute, then plan the rest from the perceived state and execute
    it with the bodies where the simulator left them (``data["world"]``)."""
    first = _backend().execute(TWO, SCT.parse_plan("(pick-up b1 t1 r0)", TWO))
    world = first.data["world"]
    assert first.ok and world.held == "b1"
    state = SCT.perception_backends.get("rule").perceive(TWO, world=world)
    assert sorted(str(a) for a in state) == first.data["final_state"]
    task = Task(BLOCKS, replace(TWO.problem, init=state))
    second = _backend().execute(task, SCT.parse_plan("(stack b1 b2 r0)", task), world=world)
    assert second.ok and _goal_met(TWO, second)
    assert second.data["world"].held is None


def test_render_gives_the_camera_image_of_a_world():
    image = _backend().render(TWO, frame_size=(64, 48))
    assert image.shape == (48, 64, 3) and image.dtype == np.uint8 and image.std() > 0


def test_the_cli_prints_clean_json_and_refuses_a_bad_plan_in_one_line(tmp_path):
    """pybullet's C code prints on import and on connecting: none of it reaches the output."""
    sct = str(Path(sys.executable).parent / "sct")
    domain, problem = tmp_path / "d.pddl", tmp_path / "p.pddl"
    domain.write_text(domain_text(SCT, "blocksworld.pddl"), encoding="utf-8")
    problem.write_text("""(define (problem p) (:domain blocksworld) (:objects b1 b2 t1 r0)
        (:init (obj b1) (obj b2) (table t1) (robot r0) (hand_free r0) (on-table b1 t1) (on-table b2 t1)
               (top b1) (top b2)) (:goal (and (above b1 b2))))""", encoding="utf-8")
    good, bad = tmp_path / "good.plan", tmp_path / "bad.plan"
    good.write_text("(pick-up b1 t1 r0)\n(stack b1 b2 r0)\n", encoding="utf-8")
    bad.write_text("(pick-up b1 t1 r0)\n(stack b1 b7 r0)\n", encoding="utf-8")
    run = subprocess.run([sct, "robot", "execute", str(domain), str(problem), str(good), "--json"],
                         check=False, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["completed"] == 2 and run.stderr == ""
    run = subprocess.run([sct, "robot", "execute", str(domain), str(problem), str(bad)],
                         check=False, capture_output=True, text=True)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.splitlines() == ["error: step 2 (stack b1 b7 r0): argument 2 of 'stack': unknown object 'b7'"]

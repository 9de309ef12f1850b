"""The ``ur5e`` robot backend (issue 12, item 3) against the loopback UR5e: a child process that
speaks RTDE on 127.0.0.N:30004 to ur-rtde's own ``RTDEReceiveInterface`` and ``RTDEIOInterface``
and serves a Robotiq gripper on 63352.  State reading, IO, a whole plan in register mode, the
peer dropping mid-plan, targets refused with the peer silent, dry runs, speed caps, time-outs,
the heartbeat watchdog, and ``sct robot execute --backend ur5e`` (exit 2 for bad input).
``RTDEControlInterface.moveL`` needs the arm itself (docs/robot-ur.md has the manual check)."""

from __future__ import annotations

import fcntl
import itertools
import math
import os
import subprocess
import sys
import tempfile
import time

import pytest
import rtde_io  # the ur extra, installed by the README's commands: these tests never skip
import rtde_receive
from click.testing import CliRunner
from sct_cli.main import cli
from sct_robot import Scene, SkillError, StepMotion, Waypoint, initial_world, plan_motions
from sct_ur import (LoopbackPeer, MotionLimits, Ur5eBackend, UrError, joints_for, reachable, register_program,
                    run_motions, tcp_pose, tcp_xyz)

from sct_sdk import Sct, Task
from sct_sdk.errors import SctError
from sct_sdk.suites import domain_text

SCT = Sct()
FAST = {"speed": 1.0, "acceleration": 2.5}  # the caps: the peer's motions take least time
_LOCKS: list = []  # the lock file of this process's block of addresses, held until it exits


def _claim_block() -> int:
    """X of a block 127.0.X.0/24 that no other process running these tests holds (pytest-xdist
    workers, test runs side by side): the peer's port 30004 is fixed, so peers must differ in
    address.  X's lock file in the temporary folder stays locked for as long as this process lives."""
    start = os.getpid() % 250
    for step in range(250):
        block = (start + step) % 250 + 1
        handle = open(os.path.join(tempfile.gettempdir(), f"sct-test-ur-127.0.{block}.lock"), "w")
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        _LOCKS.append(handle)
        return block
    raise RuntimeError("no free 127.0.X.0/24 block for the loopback UR5e: 250 test processes hold one each")


#: a distinct loopback address per peer (ur-rtde's interfaces take no port) and per test process
_BLOCK = _claim_block()
_ADDRESSES = (f"127.0.{_BLOCK}.{n}" for n in itertools.count(2))


def _task() -> Task:
    problem = SCT.suites.get("bw-classic").task(0).task.problem
    return Task(SCT.parse_domain(domain_text(SCT, problem.domain_name + ".pddl")), problem)


TASK = _task()
PLAN = SCT.solve(TASK, planner="gbfs").plan
SCENE = Scene.for_task(TASK)
HOME = SCENE.robot.home


def peer(**options) -> LoopbackPeer:
    """A loopback UR5e at a fresh address, its TCP at the scene's home, motion 20 times real time."""
    return LoopbackPeer(host=next(_ADDRESSES), **{"xyz": HOME, "time_scale": 20.0, **options})


def moves(motions) -> list[tuple[int, tuple[float, ...]]]:
    return [(m.index, p.xyz) for m in motions for p in m.waypoints if p.kind == "move"]


def test_state_is_read_through_rtde_receive_interface():
    with peer() as arm:
        receive = rtde_receive.RTDEReceiveInterface(arm.host)
        try:
            assert receive.isConnected()
            assert receive.getActualQ() == pytest.approx(joints_for(HOME))
            assert receive.getActualTCPPose() == pytest.approx(tcp_pose(HOME))
            assert tcp_xyz(receive.getActualQ()) == pytest.approx(HOME)  # joints and pose agree
            assert (receive.getRobotMode(), receive.getSafetyMode(), receive.getRuntimeState()) == (7, 1, 2)
            assert receive.getOutputIntRegister(13) == 0  # the register-mode program: idle
            assert receive.getTimestamp() > 0
        finally:
            receive.disconnect()
        setup = arm.events("setup_outputs")[0]
        assert setup["frequency"] == 500.0  # e-Series controller version: ur-rtde asks for 500 Hz
        assert {"actual_q", "actual_TCP_pose", "robot_mode", "safety_mode", "runtime_state",
                "output_int_register_12"} <= set(setup["names"])
        assert arm.events("start")


def test_rtde_io_interface_writes_reach_the_peer():
    with peer() as arm:
        io = rtde_io.RTDEIOInterface(arm.host)
        receive = rtde_receive.RTDEReceiveInterface(arm.host, 125.0)
        try:
            assert io.setStandardDigitalOut(3, True)
            assert io.setInputDoubleRegister(20, 0.25)
            assert io.setInputIntRegister(21, 7)
            assert io.setSpeedSlider(0.5)
            with pytest.raises(RuntimeError, match="already in use"):  # one writer of each input, as on the arm
                rtde_io.RTDEIOInterface(arm.host)
            deadline = time.monotonic() + 2.0
            while receive.getTargetSpeedFraction() != 0.5 and time.monotonic() < deadline:
                time.sleep(0.01)
            assert receive.getTargetSpeedFraction() == 0.5  # the last write, published back
            assert receive.getDigitalOutState(3) and receive.getActualDigitalOutputBits() == 0b1000
        finally:
            io.disconnect()
            receive.disconnect()
        written = [e["values"] for e in arm.events("input")]
        assert {"input_int_register_23": 13, "standard_digital_output_mask": 8, "standard_digital_output": 8} in written
        assert any(v.get("input_double_register_20") == 0.25 for v in written)
        assert any(v.get("input_int_register_21") == 7 for v in written)


def test_a_plan_runs_in_register_mode_with_the_gripper():
    motions = plan_motions(TASK, PLAN, SCENE, reachable=reachable)
    with peer() as arm:
        report = Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers", **FAST)
        assert report.ok, report.message
        assert (report.completed, report.total) == (len(PLAN.steps), len(PLAN.steps))
        sent = arm.events("motion")
        assert [e["target"] for e in sent] == [list(xyz) for _, xyz in moves(motions)]  # doubles, bit for bit
        assert {(e["speed"], e["acceleration"]) for e in sent} == {(1.0, 2.5)}
        commands = [e["command"] for e in arm.events("gripper") if e["command"].startswith("SET POS")]
        kinds = [p.kind for m in motions for p in m.waypoints if p.kind != "move"]
        assert commands == ["SET POS 0 GTO 1"] + ["SET POS 255 GTO 1" if k == "grip" else "SET POS 0 GTO 1"
                                                 for k in kinds]
        last = moves(motions)[-1][1]
        assert report.data["joints"] == pytest.approx(joints_for(last, near=report.data["joints"]), abs=1e-6)


def test_the_peer_dropping_mid_plan_stops_the_run_at_that_step():
    motions = plan_motions(TASK, PLAN, SCENE, reachable=reachable)
    step = moves(motions)[7][0]  # the peer drops at the 8th motion command
    with peer(drop_after_motions=7) as arm:
        report = Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers", **FAST)
        assert not report.ok
        assert report.completed == step - 1
        action = motions[step - 1].action
        assert report.message.startswith(f"step {step} {action}: lost the connection to the UR5e at {arm.host}")
        assert len(arm.events("motion")) == 7 and arm.events("drop")


def test_a_link_lost_between_data_packages_names_the_step_it_stopped():
    """The peer drops after 400 state packages (3.2 s at 125 Hz): after the start, before the end."""
    with peer(drop_after_packages=400, time_scale=2.0) as arm:
        report = Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers", **FAST)
        step = int(report.message.split()[1])
        assert not report.ok and 1 <= step <= len(PLAN.steps) and report.completed == step - 1
        assert "lost the" in report.message and arm.events("drop")


def test_a_target_outside_the_workspace_is_refused_with_the_peer_silent(tmp_path):
    scene = tmp_path / "low.toml"
    scene.write_text("[workspace]\nlow = [-0.2, -0.7, 0.0]\nhigh = [0.85, 0.7, 0.3]\n")
    with peer() as arm:
        with pytest.raises(SkillError, match=r"^step 1 \(pick-up b4 t1 r0\): the target .* is outside the workspace"):
            Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers", scene=str(scene))
        assert arm.events() == []  # nothing connected, nothing sent
        _assert_at_home(arm)


def test_an_unreachable_target_is_refused_with_the_peer_silent(tmp_path):
    scene = tmp_path / "far.toml"
    scene.write_text("[robot]\nreach = 1.5\n[workspace]\nlow = [-0.2, -0.7, 0.0]\nhigh = [1.4, 0.7, 0.7]\n"
                     "[bodies.t1]\nrole = \"fixture\"\nxyz = [1.05, 0.0, 0.01]\nsize = [0.3, 0.3, 0.02]\n")
    with peer() as arm:
        with pytest.raises(SkillError, match=r"^step 1 .*: the target .* has no inverse-kinematics solution"):
            Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers", scene=str(scene))
        assert arm.events() == []
        _assert_at_home(arm)


def test_each_target_is_checked_again_right_before_it_is_sent():
    """Motions planned elsewhere still meet the bounds: the bad one is refused, none is sent."""
    world = initial_world(TASK, SCENE)
    motions = [StepMotion(1, "(pick-up b4 t1 r0)", (Waypoint("move", (0.3, 0.0, 0.5)),), TASK.problem.init, world),
               StepMotion(2, "(put-down b4 t1 r0)", (Waypoint("move", (0.3, 0.0, 0.9)),), TASK.problem.init, world)]
    with peer() as arm:
        report = run_motions(motions, SCENE, host=arm.host, mode="registers", limits=MotionLimits(**FAST))
        assert (report.ok, report.completed) == (False, 1)
        assert report.message.startswith("step 2 (put-down b4 t1 r0): the target (0.300, 0.000, 0.900) is outside")
        assert [e["target"] for e in arm.events("motion")] == [[0.3, 0.0, 0.5]]


def test_a_dry_run_lists_every_motion_and_connects_to_nothing():
    motions = plan_motions(TASK, PLAN, SCENE, reachable=reachable)
    with peer() as arm:
        report = Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, dry_run=True)
        assert arm.events() == []
    waypoints = [p for m in motions for p in m.waypoints]
    assert report.ok and report.completed == 0 and report.data["dry_run"]
    assert report.message == f"dry run: {len(PLAN.steps)} steps, {len(waypoints)} waypoints checked; nothing was sent"
    assert len(report.data["motions"]) == len(report.data["waypoints"]) == len(waypoints)
    assert report.data["motions"][0] == f"step 1 (pick-up b4 t1 r0): {waypoints[0]}"
    assert report.data["motions"][3] == "step 1 (pick-up b4 t1 r0): grip b4"
    assert report.data["waypoints"][3] == {"step": 1, "action": "(pick-up b4 t1 r0)", "kind": "grip", "xyz": None,
                                           "body": "b4"}


@pytest.mark.parametrize("option, value, message", [
    ("speed", 1.5, "speed 1.5 is above the cap of 1.0"),
    ("acceleration", 3.0, "acceleration 3.0 is above the cap of 2.5"),
    ("speed", 0, "speed 0: give a positive number"),
    ("timeout_s", -1, "timeout_s -1: give a positive number"),
])
def test_speed_and_acceleration_above_the_caps_are_refused(option, value, message):
    with pytest.raises(UrError, match=message):
        Ur5eBackend(SCT).execute(TASK, PLAN, host="127.0.0.1", **{option: value})


def test_the_time_out_follows_the_motions_expected_duration():
    limits = MotionLimits(speed=0.1, acceleration=0.5)
    assert limits.expected_s(0.3) == pytest.approx(0.3 / 0.1 + 0.1 / 0.5)  # cruise, plus the two ramps
    assert limits.timeout_for(0.3) == pytest.approx(2 * 3.2 + 2)
    assert limits.expected_s(0.005) == pytest.approx(2 * math.sqrt(0.005 / 0.5))  # too short to reach speed
    assert MotionLimits(timeout_s=4).timeout_for(0.3) == 4


def test_a_motion_that_never_arrives_times_out_and_stops_the_arm():
    with peer(arrive=False) as arm:
        report = Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers", timeout_s=0.3, **FAST)
        assert (report.ok, report.completed) == (False, 0)
        assert report.message.startswith("step 1 (pick-up b4 t1 r0): the arm did not reach (0.453, -0.100, 0.350) "
                                         "in 0.3 s: stopped it")
        kinds = [e["kind"] for e in arm.events() if e["kind"] in ("motion", "stop")]
        assert kinds == ["motion", "stop"]


def test_the_program_stops_a_motion_whose_heartbeat_stalls():
    """The backend gone mid-motion (no heartbeat in input int register 20 for 1 s): the
    register-mode program, simulated by the peer, stops the arm short of its target."""
    with peer(time_scale=1.0) as arm:
        io = rtde_io.RTDEIOInterface(arm.host)
        receive = rtde_receive.RTDEReceiveInterface(arm.host, 125.0)
        try:
            for register, value in zip((18, 19, 20, 21, 22), (0.3, 0.0, 0.15, 0.05, 0.5)):  # x y z v a
                io.setInputDoubleRegister(register, value)
            for register, value in ((19, 1), (20, 1), (18, 1)):  # move, one heartbeat, go
                io.setInputIntRegister(register, value)
            deadline = time.monotonic() + 3.0
            while receive.getOutputIntRegister(12) != 1 and time.monotonic() < deadline:
                time.sleep(0.01)
            assert receive.getOutputIntRegister(13) == 3  # stopped
            assert 0.15 < receive.getActualTCPPose()[2] < 0.35
        finally:
            io.disconnect()
            receive.disconnect()
        assert [e["kind"] for e in arm.events() if e["kind"] in ("motion", "watchdog")] == ["motion", "watchdog"]


def test_a_grip_on_nothing_stops_the_run_at_its_step():
    with peer(grip_detects=False) as arm:
        report = Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers", **FAST)
        assert (report.ok, report.completed) == (False, 0)
        assert report.message == ("step 1 (pick-up b4 t1 r0): the gripper closed on nothing "
                                  "(no object between the fingers)")


def test_an_arm_away_from_the_plans_start_is_refused_before_it_moves():
    with peer(xyz=(0.4, 0.1, 0.3)) as arm:
        with pytest.raises(UrError, match=r"the TCP is at \(0.400, 0.100, 0.300\), not at the plan's start"):
            Ur5eBackend(SCT).execute(TASK, PLAN, host=arm.host, mode="registers")
        assert arm.events("motion") == [] and arm.events("gripper") == []


def test_no_arm_at_the_address_is_a_clear_error():
    with pytest.raises(SctError, match=r"cannot reach the UR5e at 127\.0\.\d+\.\d+ "):
        Ur5eBackend(SCT).execute(TASK, PLAN, host=next(_ADDRESSES), mode="registers")


@pytest.mark.parametrize("options, message", [
    ({"host": "127.0.0.1", "mode": "servo"}, "mode 'servo': use one of movel, registers"),
    ({"hots": "127.0.0.1"}, "takes no option 'hots'"),
    ({}, "needs the arm's address: host=IP"),
    ({"host": "127.0.0.1", "tcp_z": "0.2"}, "tcp_z '0.2': give a number from 0 to 0.5"),
    ({"host": "127.0.0.1", "frequency": 1000}, "frequency 1000: give a number from 1 to 500"),
])
def test_bad_options_are_clear_errors(options, message):
    with pytest.raises(SctError, match=message):
        Ur5eBackend(SCT).execute(TASK, PLAN, **options)


def test_the_register_program_reads_and_writes_the_backends_registers():
    program = register_program()
    assert "read_input_integer_register(18)" in program and "read_input_integer_register(19)" in program
    assert all(f"read_input_float_register({n})" in program for n in (18, 19, 20, 21, 22))
    assert "write_output_integer_register(12, seen)" in program
    assert "read_input_integer_register(20)" in program and "if stale > 500:" in program  # the watchdog
    assert f"{math.pi:.6f}, 0.000000, 0.000000]" in program  # the tool points down


def test_the_plugin_registers_ur5e_and_loads_no_ur_rtde():
    assert SCT.robot_backends.get("ur5e").name == "ur5e"
    code = "import sys, sct_ur.plugin; print(sorted(m for m in sys.modules if m.startswith(('rtde', 'ur_analytic'))))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_a_missing_ur_extra_names_the_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "rtde_receive", None)
    with pytest.raises(SctError, match=r"the UR5e backend needs \w+: pip install 'sct\[ur\]'"):
        Ur5eBackend(SCT).execute(TASK, PLAN, host="127.0.0.1", mode="registers")


@pytest.fixture
def task_files(tmp_path):
    """The blocksworld task and its plan as files, and a scene whose workspace ends at z = 0.3 m."""
    files = {"domain.pddl": domain_text(SCT, TASK.problem.domain_name + ".pddl"),
             "problem.pddl": SCT.write_problem(TASK.problem, TASK.domain),
             "plan.txt": "".join(f"{step}\n" for step in PLAN.steps),
             "low.toml": "[workspace]\nlow = [-0.2, -0.7, 0.0]\nhigh = [0.85, 0.7, 0.3]\n"}
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    return [str(tmp_path / n) for n in ("domain.pddl", "problem.pddl", "plan.txt")], str(tmp_path / "low.toml")


def sct_execute(files: list[str], *options: str):
    return CliRunner().invoke(cli, ["robot", "execute", *files, "--backend", "ur5e", *options])


def test_the_cli_dry_run_prints_every_motion_and_connects_to_nothing(task_files):
    motions = plan_motions(TASK, PLAN, SCENE, reachable=reachable)
    with peer() as arm:
        result = sct_execute(task_files[0], "--dry-run", "--option", f"host={arm.host}")
        assert arm.events() == []
    assert result.exit_code == 0, result.output
    lines = result.output.splitlines()
    assert lines[:-1] == [f"step {m.index} {m.action}: {p}" for m in motions for p in m.waypoints]
    assert lines[-1].startswith(f"ok: 0/{len(PLAN.steps)} steps - dry run:")


def test_the_cli_refuses_a_target_outside_the_workspace_in_one_line_with_the_peer_silent(task_files):
    files, low = task_files
    with peer() as arm:
        result = sct_execute(files, "--scene", low, "--option", f"host={arm.host}", "--option", "mode=registers")
        assert arm.events() == []
        _assert_at_home(arm)
    assert result.exit_code == 2
    assert result.output.count("\n") == 1
    assert result.output.startswith("error: step 1 (pick-up b4 t1 r0): the target (0.453, -0.100, 0.350) is outside")


def test_the_cli_names_the_step_where_the_link_was_lost(task_files):
    motions = plan_motions(TASK, PLAN, SCENE, reachable=reachable)
    step = moves(motions)[7][0]
    with peer(drop_after_motions=7) as arm:
        result = sct_execute(task_files[0], "--option", f"host={arm.host}", "--option", "mode=registers",
                             "--option", "speed=1.0", "--option", "acceleration=2.5")
    assert result.exit_code == 1
    assert result.output.startswith(f"stopped: {step - 1}/{len(PLAN.steps)} steps - step {step} "
                                    f"{motions[step - 1].action}: lost the connection to the UR5e at {arm.host}")


def _assert_at_home(arm: LoopbackPeer) -> None:
    receive = rtde_receive.RTDEReceiveInterface(arm.host, 125.0)
    try:
        assert receive.getActualQ() == pytest.approx(joints_for(HOME))
    finally:
        receive.disconnect()

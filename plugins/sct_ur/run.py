"""Running checked motions on the arm: each step's waypoints in order, every target checked
again right before it is sent, the first failure ending the run with a report naming the step."""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from sct_sdk.components import ExecutionReport

from .arm import MoveLArm, RegisterArm, connect_arm, where
from .errors import UrError
from .gripper import RobotiqGripper
from .kinematics import ROBOTIQ_2F85_TCP_Z, joints_for
from .limits import MotionLimits

if TYPE_CHECKING:
    from sct_robot import Scene, StepMotion

#: how far from the plan's start (the scene's home) the TCP may be when the run begins (m)
START_TOLERANCE = 0.01


def check_target(xyz: Sequence[float], scene: Scene, tcp_z: float = ROBOTIQ_2F85_TCP_Z) -> None:
    """A ``UrError`` where ``xyz`` is outside ``scene``'s workspace, beyond its reach, or has no
    tool-down joint solution."""
    space = scene.workspace
    if not space.contains(tuple(xyz)):
        raise UrError(f"the target {where(xyz)} is outside the workspace {list(space.low)}..{list(space.high)}")
    if math.dist(xyz, (0.0, 0.0, 0.0)) > scene.reach:
        raise UrError(f"the target {where(xyz)} is out of reach (the arm reaches {scene.reach} m)")
    if joints_for(xyz, tcp_z=tcp_z) is None:
        raise UrError(f"the target {where(xyz)} has no inverse-kinematics solution with the tool pointing down")


def run_motions(motions: Sequence[StepMotion], scene: Scene, *, host: str, mode: str = "movel",
                limits: MotionLimits | None = None, frequency: float = 125.0,
                tcp_z: float = ROBOTIQ_2F85_TCP_Z) -> ExecutionReport:
    """Execute ``motions`` (``sct_robot.StepMotion``s) on the UR5e at ``host``.  Reaching the arm
    or finding it away from the plan's start raises; from the first step on, a failure (a lost
    connection, a time-out, a refused target, the gripper closing on nothing) stops the run:
    ``ok=False``, ``completed`` the steps before it, the message naming the step."""
    limits = limits or MotionLimits()
    arm = connect_arm(mode, host, frequency)
    gripper = None
    try:
        gripper = RobotiqGripper(host)
        start = arm.receiver.tcp()[:3]
        home = scene.robot.home
        if math.dist(start, home) > START_TOLERANCE:
            raise UrError(f"the TCP is at {where(start)}, not at the plan's start {where(home)} (the scene's "
                          "robot.home): move the arm there first")
        gripper.activate()
        return _steps(motions, scene, arm, gripper, limits, tcp_z)
    finally:
        if gripper is not None:
            gripper.close()
        arm.close()


def _steps(motions: Sequence[StepMotion], scene: Scene, arm: RegisterArm | MoveLArm, gripper: RobotiqGripper,
           limits: MotionLimits, tcp_z: float) -> ExecutionReport:
    data: dict[str, Any] = {"mode": arm.mode, "host": arm.host, "steps": []}
    first = next((p.kind for m in motions for p in m.waypoints if p.kind in ("grip", "release")), None)
    if first == "grip":
        gripper.release()  # the plan starts with an empty hand: open it before the first grasp
    for motion in motions:
        began = time.perf_counter()
        try:
            for point in motion.waypoints:
                if point.kind == "move":
                    check_target(point.xyz, scene, tcp_z)
                    arm.move(point.xyz, limits)
                elif point.kind == "grip":
                    gripper.grip()
                elif point.kind == "release":
                    gripper.release()
                else:
                    raise UrError(f"unknown waypoint kind {point.kind!r}")
        except UrError as exc:
            data["joints"] = _joints(arm)
            return ExecutionReport(motion.index - 1, len(motions), False, f"step {motion.index} {motion.action}: {exc}",
                                   data)
        data["steps"].append({"step": motion.index, "seconds": round(time.perf_counter() - began, 3)})
    data["joints"] = _joints(arm)
    return ExecutionReport(len(motions), len(motions), True, f"executed {len(motions)} steps on the UR5e at {arm.host}",
                           data)


def _joints(arm: RegisterArm | MoveLArm) -> list[float] | None:
    try:
        return list(arm.receiver.joints())
    except UrError:
        return None


"""The UR5e over ur-rtde 1.6 (the ``ur`` extra: ``pip install 'sct[ur]'``): the ``ur5e`` robot
backend (a plan's skills as straight-line tool-down TCP motions, capped and timed out, by
``moveL`` or by the register-mode program), a Robotiq gripper client, UR5e kinematics, and a
loopback UR5e (RTDE and gripper) for tests and dry checks.  ur-rtde loads on first use."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "MoveLArm": "arm",
    "RegisterArm": "arm",
    "connect_arm": "arm",
    "Ur5eBackend": "backend",
    "ConnectionLost": "errors",
    "GripperError": "errors",
    "MotionTimeout": "errors",
    "UrError": "errors",
    "RobotiqGripper": "gripper",
    "HOME_Q": "kinematics",
    "ROBOTIQ_2F85_TCP_Z": "kinematics",
    "TOOL_DOWN": "kinematics",
    "joints_for": "kinematics",
    "reachable": "kinematics",
    "tcp_pose": "kinematics",
    "tcp_xyz": "kinematics",
    "MAX_ACCELERATION": "limits",
    "MAX_SPEED": "limits",
    "MotionLimits": "limits",
    "LoopbackPeer": "loopback",
    "PeerConfig": "peer_config",
    "check_target": "run",
    "run_motions": "run",
    "register_program": "urscript",
}

if TYPE_CHECKING:
    from .arm import MoveLArm, RegisterArm, connect_arm
    from .backend import Ur5eBackend
    from .errors import ConnectionLost, GripperError, MotionTimeout, UrError
    from .gripper import RobotiqGripper
    from .kinematics import (
               HOME_Q,
               ROBOTIQ_2F85_TCP_Z,
               TOOL_DOWN,
               joints_for,
               reachable,
               tcp_pose,
               tcp_xyz,
    )
    from .limits import MAX_ACCELERATION, MAX_SPEED, MotionLimits
    from .loopback import LoopbackPeer
    from .peer_config import PeerConfig
    from .run import check_target, run_motions
    from .urscript import register_program

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["HOME_Q", "MAX_ACCELERATION", "MAX_SPEED", "ROBOTIQ_2F85_TCP_Z", "TOOL_DOWN", "ConnectionLost",
           "GripperError", "LoopbackPeer", "MotionLimits", "MotionTimeout", "MoveLArm", "PeerConfig", "RegisterArm",
           "RobotiqGripper", "Ur5eBackend", "UrError", "check_target", "connect_arm", "joints_for", "reachable",
           "register_program", "run_motions", "tcp_pose", "tcp_xyz"]

"""UR5e kinematics for tool-down poses (``ur_analytic_ik``): joints for a TCP position with the
tool pointing straight down, reachability, and the TCP pose as the controller writes it."""

from __future__ import annotations

import math
from collections.abc import Sequence

from .extra import need

#: tool pointing straight down in the base frame (z of the tool along -z of the base)
TOOL_DOWN = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0))
#: the same orientation as the controller's rotation vector (a half turn about x)
TOOL_DOWN_ROTVEC = (math.pi, 0.0, 0.0)
#: the usual UR5e home: upright, tool down
HOME_Q = (0.0, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0)
#: flange to the fingertip centre of a Robotiq 2F-85 on the flange (metres along the tool z):
#: set the same TCP on the arm (PolyScope: Installation > TCP)
ROBOTIQ_2F85_TCP_Z = 0.174
#: the UR5e's joint ranges (the elbow's is narrowed to a half turn each way, as UR's URDFs do)
JOINT_LIMITS = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)

Xyz = tuple[float, float, float]
Joints = tuple[float, float, float, float, float, float]


def tcp_pose(xyz: Sequence[float]) -> tuple[float, ...]:
    """``[x, y, z, rx, ry, rz]`` of a tool-down TCP at ``xyz``, as ``moveL`` takes it."""
    return (*map(float, xyz), *TOOL_DOWN_ROTVEC)


def _matrix(translation: Sequence[float], rotation: Sequence[Sequence[float]] | None = None):
    np = need("numpy")
    matrix = np.eye(4)
    if rotation is not None:
        matrix[:3, :3] = np.array(rotation)
    matrix[:3, 3] = translation
    return matrix


def joints_for(xyz: Sequence[float], near: Sequence[float] = HOME_Q,
               tcp_z: float = ROBOTIQ_2F85_TCP_Z) -> Joints | None:
    """The UR5e joints within ``JOINT_LIMITS`` that put a tool-down TCP at ``xyz`` (the solution
    closest to ``near``), or ``None`` where none does."""
    ik = need("ur_analytic_ik").ur5e
    target, tcp = _matrix(xyz, TOOL_DOWN), _matrix((0.0, 0.0, tcp_z))
    for q in ik.inverse_kinematics_closest_with_tcp(target, tcp, *map(float, near)):
        if all(abs(v) <= limit for v, limit in zip(q, JOINT_LIMITS)):
            return tuple(float(v) for v in q)  # type: ignore[return-value]
    return None


def reachable(xyz: Sequence[float], tcp_z: float = ROBOTIQ_2F85_TCP_Z) -> bool:
    """Whether the UR5e can put a tool-down TCP at ``xyz``."""
    return joints_for(xyz, tcp_z=tcp_z) is not None


def tcp_xyz(q: Sequence[float], tcp_z: float = ROBOTIQ_2F85_TCP_Z) -> Xyz:
    """The TCP position of joints ``q`` (forward kinematics)."""
    np = need("numpy")
    flange = need("ur_analytic_ik").ur5e.forward_kinematics(*map(float, q))
    point = flange[:3, 3] + flange[:3, 2] * tcp_z
    return tuple(float(v) for v in np.asarray(point))  # type: ignore[return-value]

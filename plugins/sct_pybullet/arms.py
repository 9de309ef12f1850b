"""The arms: a UR5e (the URDF of ``urdf.py``, ``ur_analytic_ik``) and optionally a Franka Panda
(pybullet_data's URDF, pybullet's ``calculateInverseKinematics``).  Both point the tool down, the
robot's base at the origin: the UR5e's TCP rotation is ``diag(1, -1, -1)`` in the base frame; the
Panda's hand is turned a quarter about the tool axis from that, so that both close their fingers
along the base x (bodies stand side by side along y)."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from sct_sdk.errors import SctError

from .extra import need
from .urdf import (
    FINGER_JOINTS,
    FINGER_TRAVEL,
    JOINTS,
    LIMITS,
    TCP_OFFSET,
    ur5e_urdf_path,
)

#: the TCP's rotation: the tool points down
TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
#: a solution within this of its target counts as reached (m)
REACH_TOLERANCE = 1e-3
#: rounds of pybullet's IK for the Panda, each from where the last stopped
ROUNDS = 5


class Arm(ABC):
    """One arm in one pybullet client: its joints, the TCP link, IK, the gripper."""

    name = ""
    #: the TCP's rotation in the base frame
    rotation = TOOL_DOWN

    def __init__(self, client: Any, body: int, joints: list[int], tcp_link: int, fingers: list[int],
                 finger_travel: float) -> None:
        self.client, self.body, self.joints, self.tcp_link = client, body, joints, tcp_link
        self.fingers, self.finger_travel = fingers, finger_travel

    @abstractmethod
    def solve(self, xyz, seed: np.ndarray) -> np.ndarray | None:
        """Joint values that put the TCP at ``xyz``, tool down, closest to ``seed``; ``None`` when none does."""

    def joint_values(self) -> np.ndarray:
        """The arm's joint values now."""
        return np.array([s[0] for s in self.client.getJointStates(self.body, self.joints)])

    def set_joints(self, q: np.ndarray) -> None:
        """Put the arm at ``q`` and hold it there (the motors' targets follow, so gravity and a
        held body do not pull it away while the simulation steps)."""
        for joint, value in zip(self.joints, q):
            self.client.resetJointState(self.body, joint, float(value))
        self.client.setJointMotorControlArray(self.body, self.joints, self.client.POSITION_CONTROL,
                                              targetPositions=[float(v) for v in q], forces=[500.0] * len(q))

    def set_opening(self, width: float) -> None:
        """Open the fingers to ``width`` m between them (within their travel)."""
        each = min(max(width / 2, 0.0), self.finger_travel)
        for joint in self.fingers:
            self.client.resetJointState(self.body, joint, each)
        self.client.setJointMotorControlArray(self.body, self.fingers, self.client.POSITION_CONTROL,
                                              targetPositions=[each] * len(self.fingers),
                                              forces=[50.0] * len(self.fingers))

    def tcp(self) -> np.ndarray:
        """The TCP's position in the base frame (pybullet's forward kinematics)."""
        state = self.client.getLinkState(self.body, self.tcp_link, computeForwardKinematics=True)
        return np.array(state[4])


def _joint_index(client: Any, body: int) -> dict[str, int]:
    return {client.getJointInfo(body, j)[1].decode(): j for j in range(client.getNumJoints(body))}


def _link_index(client: Any, body: int) -> dict[str, int]:
    return {client.getJointInfo(body, j)[12].decode(): j for j in range(client.getNumJoints(body))}


class UR5e(Arm):
    """The UR5e with its gripper; IK by ``ur_analytic_ik.ur5e.inverse_kinematics_with_tcp``."""

    name = "ur5e"
    #: the seed of the home pose's IK: elbow up, wrist over the table
    HOME_SEED = np.array([math.pi, -math.pi / 2, math.pi / 2, -math.pi / 2, -math.pi / 2, 0.0])

    def __init__(self, client: Any) -> None:
        body = client.loadURDF(str(ur5e_urdf_path()), useFixedBase=True)
        joints, links = _joint_index(client, body), _link_index(client, body)
        super().__init__(client, body, [joints[n] for n in JOINTS], links["tcp"],
                         [joints[n] for n in FINGER_JOINTS], FINGER_TRAVEL)
        self._ik = need("ur_analytic_ik").ur5e
        self._tcp = np.eye(4)
        self._tcp[2, 3] = TCP_OFFSET
        self._limits = np.array(LIMITS)

    def solve(self, xyz, seed: np.ndarray) -> np.ndarray | None:
        """Of all analytic solutions, each joint turned by whole turns to lie nearest ``seed`` (the
        library's own ``closest`` compares angles unwrapped, so across pi it jumps branches), the
        one nearest ``seed`` within the limits."""
        target = np.eye(4)
        target[:3, :3], target[:3, 3] = self.rotation, xyz
        best, distance = None, math.inf
        for q in self._ik.inverse_kinematics_with_tcp(target, self._tcp):
            q = seed + (np.asarray(q) - seed + math.pi) % (2 * math.pi) - math.pi
            if np.all(np.abs(q) <= self._limits) and (d := float(np.sum((q - seed) ** 2))) < distance:
                best, distance = q, d
        return best


class Panda(Arm):
    """pybullet_data's Franka Panda; IK by pybullet's ``calculateInverseKinematics`` (damped least
    squares from the current joints, up to ``ROUNDS`` rounds), each solution checked by forward
    kinematics."""

    name = "panda"
    rotation = TOOL_DOWN @ np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    HOME_SEED = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, math.pi / 4])

    def __init__(self, client: Any) -> None:
        data = need("pybullet_data")
        body = client.loadURDF(f"{data.getDataPath()}/franka_panda/panda.urdf", useFixedBase=True)
        joints, links = _joint_index(client, body), _link_index(client, body)
        super().__init__(client, body, [joints[f"panda_joint{i}"] for i in range(1, 8)], links["panda_grasptarget"],
                         [joints["panda_finger_joint1"], joints["panda_finger_joint2"]], 0.04)
        infos = [client.getJointInfo(body, j) for j in self.joints]
        self._lower = np.array([i[8] for i in infos])
        self._upper = np.array([i[9] for i in infos])
        self._down = client.getQuaternionFromEuler((math.pi, 0.0, math.pi / 2))

    def solve(self, xyz, seed: np.ndarray) -> np.ndarray | None:
        before = self.joint_values()
        self._put(seed)
        q, reached = seed, False
        for _ in range(ROUNDS):  # each round starts where the last one stopped
            q = np.array(self.client.calculateInverseKinematics(
                self.body, self.tcp_link, list(map(float, xyz)), self._down, maxNumIterations=200,
                residualThreshold=1e-5, lowerLimits=list(self._lower), upperLimits=list(self._upper),
                jointRanges=list(self._upper - self._lower), restPoses=list(map(float, seed)))[:len(self.joints)])
            self._put(q)
            reached = np.linalg.norm(self.tcp() - np.asarray(xyz)) <= REACH_TOLERANCE
            if reached:
                break
        self._put(before)
        inside = np.all(q >= self._lower - 1e-6) and np.all(q <= self._upper + 1e-6)
        return q if reached and inside else None

    def _put(self, q: np.ndarray) -> None:
        for joint, value in zip(self.joints, q):
            self.client.resetJointState(self.body, joint, float(value))


ARMS: dict[str, type[Arm]] = {"ur5e": UR5e, "panda": Panda}


def load_arm(client: Any, name: str) -> Arm:
    """The arm ``name`` loaded into ``client``."""
    if name not in ARMS:
        raise SctError(f"unknown arm {name!r}: one of {', '.join(ARMS)}")
    return ARMS[name](client)

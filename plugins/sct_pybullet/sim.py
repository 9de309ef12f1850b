"""One PyBullet world: its own ``BulletClient(pybullet.DIRECT)``, an arm, boxes, grasps.

Motion is kinematic: the TCP moves along a straight line in steps of ``STEP_M``, each step's
joints from IK (seeded with the step before) set with ``resetJointState`` and held by the
position motors, then one ``stepSimulation`` (1/240 s), so held and pushed bodies follow under
physics.  Setting joints is exact and costs no controller tuning; the objects are what the
physics decides.  A level travel move whose straight line the arm cannot follow (it crosses the
column above the base, where no tool-down solution exists) goes around the base on an arc at the
same height instead.  A grasp is a fixed constraint between the TCP link and the body (its collisions
with the arm off while held), removed on release.  Every path is solved before it is followed, so a
pose the arm cannot reach is refused with nothing moved.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sct_sdk.errors import SctError

from .arms import Arm, load_arm
from .extra import need, quiet

#: the TCP's step along a line (m)
STEP_M = 0.005
#: a larger joint change between two steps is a flip or a singularity, not a straight line (rad)
MAX_JOINT_STEP = 0.25
#: the smallest radius (from the base's axis) of a travel move that goes around the base (m)
ARC_RADIUS = 0.3
#: simulation steps after a grip or a release, for the bodies to settle
SETTLE_STEPS = 30
TIME_STEP = 1 / 240
#: the mass of a movable box (kg); fixtures are static
BOX_MASS = 0.1
#: a grip closes on a body when the TCP is within this of the body's box (m)
GRIP_MARGIN = 0.005


class ReachError(SctError):
    """A TCP position the arm cannot reach with the tool down (or not along a straight line)."""

    def __init__(self, xyz: Sequence[float], why: str = "no IK solution with the tool down") -> None:
        self.xyz = tuple(float(v) for v in xyz)
        super().__init__(f"({', '.join(f'{v:.3f}' for v in self.xyz)}) is unreachable: {why}")


@dataclass(frozen=True)
class Box:
    """A body to add: its centre (m), its size (dx, dy, dz) m (a ``cylinder`` stands upright,
    ``dx`` across), its colour; ``movable`` ones have mass, the rest are fixed."""

    name: str
    xyz: tuple[float, float, float]
    size: tuple[float, float, float]
    rgba: tuple[float, ...] = (0.6, 0.6, 0.6, 1.0)
    movable: bool = True
    shape: str = "box"


class Sim:
    """One simulated cell: the arm at the origin, boxes by name, at most one held."""

    def __init__(self, arm: str = "ur5e") -> None:
        pybullet = need("pybullet")
        with quiet():
            self.client: Any = need("pybullet_utils.bullet_client").BulletClient(pybullet.DIRECT)
            self.arm: Arm = load_arm(self.client, arm)
        self.client.setGravity(0, 0, -9.81)
        self.client.setTimeStep(TIME_STEP)
        floor = self.client.createCollisionShape(self.client.GEOM_PLANE)
        self.client.createMultiBody(0.0, floor, -1, [0, 0, 0])
        self.bodies: dict[str, int] = {}
        self.sizes: dict[str, tuple[float, float, float]] = {}
        #: the fingers' opening while not holding (m): what is gripped plus a margin, so they
        #: pass between bodies standing close
        self.open_width = 2 * self.arm.finger_travel
        self.held: str | None = None
        self._grasp: int | None = None
        self.steps = 0

    def close(self) -> None:
        """Disconnect the client."""
        self.client.disconnect()

    def add_box(self, box: Box) -> int:
        """Add ``box``; its pybullet body id."""
        if box.shape == "cylinder":
            radius, height = box.size[0] / 2, box.size[2]
            shape = self.client.createCollisionShape(self.client.GEOM_CYLINDER, radius=radius, height=height)
            visual = self.client.createVisualShape(self.client.GEOM_CYLINDER, radius=radius, length=height,
                                                   rgbaColor=list(box.rgba))
        else:
            half = [s / 2 for s in box.size]
            shape = self.client.createCollisionShape(self.client.GEOM_BOX, halfExtents=half)
            visual = self.client.createVisualShape(self.client.GEOM_BOX, halfExtents=half, rgbaColor=list(box.rgba))
        body = self.client.createMultiBody(BOX_MASS if box.movable else 0.0, shape, visual, list(box.xyz))
        self.client.changeDynamics(body, -1, lateralFriction=0.9, restitution=0.0)
        self.bodies[box.name] = body
        self.sizes[box.name] = box.size
        return body

    def add_support(self, xyz: Sequence[float], size: Sequence[float]) -> None:
        """A fixed, unnamed box (a drawer's runners): it holds bodies up, and is no body of ``poses``."""
        half = [s / 2 for s in size]
        shape = self.client.createCollisionShape(self.client.GEOM_BOX, halfExtents=half)
        visual = self.client.createVisualShape(self.client.GEOM_BOX, halfExtents=half, rgbaColor=[0.3, 0.3, 0.3, 1])
        self.client.createMultiBody(0.0, shape, visual, list(xyz))

    def poses(self) -> dict[str, tuple[float, float, float]]:
        """Each box's centre now."""
        return {name: tuple(self.client.getBasePositionAndOrientation(body)[0]) for name, body in self.bodies.items()}

    def home(self, xyz: Sequence[float]) -> None:
        """Put the arm with the TCP at ``xyz``, tool down, fingers open."""
        q = self.arm.solve(xyz, self.arm.HOME_SEED)
        if q is None:
            raise ReachError(xyz, "the home pose has no IK solution")
        self.arm.set_joints(q)
        self.arm.set_opening(self.open_width)

    def line(self, start_q: np.ndarray, start: Sequence[float], end: Sequence[float]) -> list[np.ndarray]:
        """The joints of each step of a straight TCP line from ``start`` (at ``start_q``) to ``end``;
        nothing moves.  A ``ReachError`` names the first point off the arm's reach."""
        start, end = np.asarray(start, float), np.asarray(end, float)
        count = max(1, math.ceil(np.linalg.norm(end - start) / STEP_M))
        path, q = [], start_q
        for i in range(1, count + 1):
            point = start + (end - start) * i / count
            nxt = self.arm.solve(point, q)
            if nxt is None:
                raise ReachError(point)
            if np.max(np.abs(nxt - q)) > MAX_JOINT_STEP:
                raise ReachError(point, "the straight line passes a singularity or a joint limit")
            path.append(nxt)
            q = nxt
        return path

    def around(self, start_q: np.ndarray, start: Sequence[float], end: Sequence[float]) -> list[np.ndarray]:
        """A level travel move around the base, for where the straight line cannot go (across the
        column above the base, where no tool-down solution exists): out to ``ARC_RADIUS`` (or the
        ends' radius, if larger), along the arc of that radius, and in to ``end``, all at the ends'
        height in straight pieces; the short way round, else the long way (a joint limit in the
        way).  Nothing moves; the short way's ``ReachError`` when neither goes."""
        (ax, ay, z), (bx, by, _) = start, end
        radius = max(math.hypot(ax, ay), math.hypot(bx, by), ARC_RADIUS)
        a, b = math.atan2(ay, ax), math.atan2(by, bx)
        short = (b - a + math.pi) % (2 * math.pi) - math.pi
        failure = None
        for turn in (short, short - math.copysign(2 * math.pi, short)):
            count = max(1, math.ceil(abs(turn) * radius / STEP_M))
            points = [(radius * math.cos(a + turn * i / count), radius * math.sin(a + turn * i / count), z)
                      for i in range(count + 1)]
            try:
                return self._through(start_q, start, [*points, end])
            except ReachError as exc:
                failure = failure or exc
        raise failure

    def _through(self, start_q: np.ndarray, start: Sequence[float], points: Sequence[Sequence[float]]) -> list[np.ndarray]:
        """Straight lines from ``start`` through ``points`` in turn."""
        path, q, here = [], start_q, start
        for point in points:
            if math.dist(here, point) > 1e-9:
                path += self.line(q, here, point)
                q, here = path[-1], point
        return path

    def follow(self, path: Sequence[np.ndarray], each: Callable[[], None] | None = None, substeps: int = 1) -> None:
        """Set the arm to each joint vector of ``path`` in turn, ``substeps`` simulation steps
        each (more is slower: what rides on a dragged body keeps up); ``each()`` after every point."""
        for q in path:
            self.arm.set_joints(q)
            self.step(substeps)
            if each is not None:
                each()

    def step(self, count: int = 1) -> None:
        """``count`` simulation steps."""
        for _ in range(count):
            self.client.stepSimulation()
        self.steps += count

    def between_fingers(self, name: str) -> bool:
        """The TCP is inside ``name`` (its size grown by ``GRIP_MARGIN``): a grip would close on it."""
        where, turn = self.client.getBasePositionAndOrientation(self.bodies[name])
        inverse = self.client.invertTransform(where, turn)
        local, _ = self.client.multiplyTransforms(*inverse, self.arm.tcp().tolist(), (0, 0, 0, 1))
        return all(abs(v) <= s / 2 + GRIP_MARGIN for v, s in zip(local, self.sizes[name]))

    def grip(self, name: str) -> bool:
        """Close the fingers; if ``name`` is between them, attach it to the TCP where it is (true),
        else they close on nothing (false)."""
        if self.held is not None:
            raise SctError(f"cannot grip {name}: already holding {self.held}")
        if not self.between_fingers(name):
            self.arm.set_opening(0.0)
            return False
        body = self.bodies[name]
        state = self.client.getLinkState(self.arm.body, self.arm.tcp_link, computeForwardKinematics=True)
        tcp_inverse = self.client.invertTransform(state[4], state[5])
        where, turn = self.client.getBasePositionAndOrientation(body)
        offset, rotation = self.client.multiplyTransforms(*tcp_inverse, where, turn)
        for link in range(-1, self.client.getNumJoints(self.arm.body)):
            self.client.setCollisionFilterPair(self.arm.body, body, link, -1, 0)
        self.arm.set_opening(self.sizes[name][0])
        self._grasp = self.client.createConstraint(self.arm.body, self.arm.tcp_link, body, -1,
                                                   self.client.JOINT_FIXED, [0, 0, 0], offset, [0, 0, 0],
                                                   parentFrameOrientation=rotation)
        self.client.changeConstraint(self._grasp, maxForce=200)
        self.held = name
        return True

    def release(self) -> None:
        """Open the fingers and let go of the held body (if any); it falls where physics says."""
        if self._grasp is not None:
            self.client.removeConstraint(self._grasp)
            body = self.bodies[self.held]
            for link in range(-1, self.client.getNumJoints(self.arm.body)):
                self.client.setCollisionFilterPair(self.arm.body, body, link, -1, 1)
        self._grasp, self.held = None, None
        self.arm.set_opening(self.open_width)

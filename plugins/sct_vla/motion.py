"""A checked action chunk on the simulated arm of a ``sct_pybullet.Cell``.

Each row ``[dx, dy, dz, drx, dry, drz, gripper]`` moves the TCP by ``(dx, dy, dz)`` along a
straight line (IK in 5 mm steps, the tool pointing down), then applies its gripper command: a
command crossing 0.5 upwards closes the fingers (gripping the body between them, if any), one
crossing it downwards opens them.  The simulated arm keeps the tool pointing down, as every
skill does: a row's rotation within ``turn_tolerance`` is ignored, a larger one refuses the
chunk.  Every row is solved into joints before the first moves, so a chunk with a target the
arm cannot reach is refused whole.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from sct_pybullet import ReachError, Segment

from sct_sdk.errors import SctError

from .chunks import COLUMNS, ActionChunk, ChunkError

if TYPE_CHECKING:
    from sct_pybullet import Cell

#: a gripper command at or above this closes the fingers
CLOSE_AT = 0.5
#: a row's rotation (rad, about any axis) this executor ignores: the tool stays pointing down
TURN_TOLERANCE = 0.05


class SimArm:
    """The arm of ``cell``, driven by chunks; ``closed`` is the gripper's last command."""

    def __init__(self, cell: Cell, turn_tolerance: float = TURN_TOLERANCE) -> None:
        arm = cell.sim.arm
        if len(arm.joints) != 6:
            raise SctError(f"the vla robot backend drives a 6-joint arm (the policy's state is 6 joints and the "
                           f"gripper): {arm.name} has {len(arm.joints)}")
        self.cell, self.turn_tolerance = cell, turn_tolerance
        self.closed = cell.sim.held is not None

    def tcp(self) -> tuple[float, float, float]:
        """The TCP's position now (m, the base frame)."""
        return tuple(float(v) for v in self.cell.sim.arm.tcp())  # type: ignore[return-value]

    def state(self) -> np.ndarray:
        """The robot state a policy sees: the 6 joint angles (rad) and the gripper (0 open, 1 closed)."""
        return np.append(self.cell.sim.arm.joint_values(), 1.0 if self.closed else 0.0)

    def solve(self, chunk: ActionChunk) -> list[tuple[np.ndarray, ...]]:
        """Each row's joint path (empty for a row that does not translate); nothing moves.  A
        ``ChunkError`` names the first row that turns the tool or leaves the arm's reach."""
        paths, q, here = [], self.cell.sim.arm.joint_values(), np.asarray(self.tcp())
        for row, (delta, target) in enumerate(zip(chunk.deltas, chunk.targets)):
            turn = np.abs(delta[3:6])
            if turn.max() > self.turn_tolerance:
                axis = COLUMNS[3 + int(turn.argmax())]
                raise ChunkError(f"action chunk row {row}, {axis}: a turn of {turn.max():.3f} rad; this executor "
                                 f"keeps the tool pointing down (tolerance {self.turn_tolerance:g} rad)")
            if math.dist(here, target) <= 1e-9:
                paths.append(())
                continue
            try:
                path = self.cell.sim.line(q, here, target)
            except ReachError as exc:
                raise ChunkError(f"action chunk row {row}: the target {exc}") from None
            paths.append(tuple(path))
            q, here = path[-1], target
        return paths

    def run(self, chunk: ActionChunk, paths: list[tuple[np.ndarray, ...]], each: Callable[[], None] | None = None) -> None:
        """Move along ``paths`` (``solve``'s) row by row, each row's gripper command after its motion."""
        for delta, path in zip(chunk.deltas, paths):
            if path:
                self.cell.run([Segment("path", path)], each)
            closing = bool(delta[6] >= CLOSE_AT)
            if closing == self.closed:
                continue
            self.closed = closing
            if not closing:
                self.cell.run([Segment("release")], each)
            elif (body := self._nearest()) is not None:
                self.cell.run([Segment("grip", body=body)], each)  # closes on air unless it is between the fingers

    def _nearest(self) -> str | None:
        """The movable body whose centre is nearest the TCP (what a closing gripper may take)."""
        tcp, bodies = np.asarray(self.tcp()), self.cell.scene.bodies
        poses = {name: pose for name, pose in self.cell.sim.poses().items() if bodies[name].role != "fixture"}
        return min(poses, key=lambda name: float(np.linalg.norm(np.asarray(poses[name]) - tcp)), default=None)

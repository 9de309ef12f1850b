"""A task's scene in a ``Sim``: the bodies where a ``World`` puts them (a container standing on
nothing on a fixed runner box), the arm at the TCP's home, each plan step's waypoints solved into
joint paths before anything moves, run, and read back as a ``World`` for the ``rule`` perception."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from sct_robot import (
           PerceptionNoise,
           RuleThresholds,
           Scene,
           SkillError,
           StepMotion,
           World,
           initial_world,
           rule_state,
)

from sct_sdk.model import State, Task

from .sim import SETTLE_STEPS, Box, ReachError, Sim

#: simulation steps per path point while sliding a container (slower, so what stands in it rides along)
SLIDE_SUBSTEPS = 6
#: the fingers open this much wider than the widest object they grip (m)
FINGER_MARGIN = 0.01


@dataclass(frozen=True)
class Segment:
    """One piece of a step's motion: a joint ``path`` to follow, or a ``grip`` / ``release`` of ``body``."""

    kind: str  # path | grip | release
    path: tuple[np.ndarray, ...] = ()
    body: str | None = None


class Cell:
    """``task``'s scene simulated: ``world`` (default: the task's initial atoms laid out in the scene)
    is where the bodies start; ``arm`` (default: the scene's) stands at the origin."""

    def __init__(self, task: Task, scene: Scene, arm: str | None = None, world: World | None = None) -> None:
        self.task, self.scene = task, scene
        self.world = world or initial_world(task, scene)
        self.sim = Sim(arm or scene.robot.arm)
        for name, pose in self.world.poses.items():
            body = scene.bodies[name]
            self.sim.add_box(Box(name, tuple(pose), tuple(body.size), tuple(body.colour()), body.role != "fixture",
                                 body.shape))
        for name, body in scene.bodies.items():
            if body.role == "container" and name in self.world.poses:
                self._runner(name)
        widths = [b.size[0] for n, b in scene.bodies.items() if b.role == "object" and n in self.world.poses]
        self.sim.open_width = min(2 * self.sim.arm.finger_travel, max(widths, default=0.0) + FINGER_MARGIN)
        self.sim.home(self.world.tcp)
        if self.world.held is not None:
            self.sim.grip(self.world.held)
        self.sim.step(SETTLE_STEPS)

    def close(self) -> None:
        self.sim.close()

    @classmethod
    @contextmanager
    def given(cls, task: Task, options: Mapping[str, Any]) -> Iterator["Cell"]:
        """The backend options' ``cell`` (left open), or a new one from ``scene`` (a path or a
        ``Scene``; default: the domain's), ``arm`` and ``world``, closed after."""
        cell = options.get("cell")
        if cell is not None:
            yield cell
            return
        cell = cls(task, Scene.of(task, options.get("scene")), options.get("arm"), options.get("world"))
        try:
            yield cell
        finally:
            cell.close()

    def _runner(self, container: str) -> None:
        """A fixed box from the floor up to ``container``, over its closed and open footprints (the
        cabinet a drawer slides in), unless it stands on the floor or on a fixture."""
        body, (x, y, _) = self.scene.bodies[container], self.world.anchors.get(container, self.world.poses[container])
        height = self.world.poses[container][2] - body.size[2] / 2
        if height <= 1e-3 or self._on_fixture(container, height):
            return
        pull = body.pull
        centre = (x + pull[0] / 2, y + pull[1] / 2, height / 2)
        self.sim.add_support(centre, (body.size[0] + abs(pull[0]), body.size[1] + abs(pull[1]), height))

    def _on_fixture(self, name: str, bottom: float) -> bool:
        """A fixture's top is at ``bottom`` under ``name``'s centre."""
        x, y, _ = self.world.poses[name]
        for other, (fx, fy, fz) in self.world.poses.items():
            fixture = self.scene.bodies[other]
            if fixture.role == "fixture" and abs(fz + fixture.size[2] / 2 - bottom) <= 1e-3 \
                    and abs(x - fx) <= fixture.size[0] / 2 and abs(y - fy) <= fixture.size[1] / 2:
                return True
        return False

    def reachable(self, xyz) -> bool:
        """The arm can put the TCP at ``xyz`` with the tool down (from its home posture)."""
        return self.sim.arm.solve(xyz, self.sim.arm.HOME_SEED) is not None

    def segments(self, motions: list[StepMotion]) -> list[list[Segment]]:
        """Every step's motion as joint paths, from the arm's joints now; nothing moves.  A line
        the arm cannot follow is a ``SkillError`` naming its step."""
        q, here = self.sim.arm.joint_values(), self.world.tcp
        out = []
        for motion in motions:
            pieces = []
            for point in motion.waypoints:
                if point.kind != "move":
                    pieces.append(Segment(point.kind, body=point.body))
                    continue
                try:
                    path = self._path(q, here, point.xyz)
                except ReachError as exc:
                    raise SkillError(motion.index, motion.action, f"the move to {exc}") from None
                pieces.append(Segment("path", tuple(path)))
                q, here = path[-1], point.xyz
            out.append(pieces)
        return out

    def _path(self, q: np.ndarray, here, there) -> list[np.ndarray]:
        """The straight line from ``here`` to ``there``, or for a level travel move the arm cannot
        make straight, the way around the base; the straight line's ``ReachError`` if neither."""
        try:
            return self.sim.line(q, here, there)
        except ReachError:
            if abs(here[2] - there[2]) <= 1e-9:
                try:
                    return self.sim.around(q, here, there)
                except ReachError:
                    pass
            raise  # the straight line's

    def run(self, pieces: list[Segment], each: Callable[[], None] | None = None) -> None:
        """Do one step's segments; ``each()`` after every path point and every grip or release."""
        sim = self.sim
        for piece in pieces:
            if piece.kind == "path":
                sliding = sim.held is not None and self.scene.bodies[sim.held].role == "container"
                sim.follow(piece.path, each, SLIDE_SUBSTEPS if sliding else 1)
                continue
            sim.step(SETTLE_STEPS)  # the held body catches up with the TCP
            sim.grip(piece.body) if piece.kind == "grip" else sim.release()
            sim.step(SETTLE_STEPS)
            if each is not None:
                each()

    def world_now(self, expected: World) -> World:
        """The world as the simulator has it: body poses, what is held, the TCP; the tracked atoms
        and the containers' closed poses (no camera sees them) from ``expected``."""
        return replace(expected, poses=self.sim.poses(), held=self.sim.held, tcp=tuple(map(float, self.sim.arm.tcp())))

    def perceive(self, expected: World | None = None, thresholds: RuleThresholds | None = None,
                 noise: PerceptionNoise | None = None, trial: int = 0) -> State:
        """The ``rule`` perception of the simulator's world (``expected`` gives what no camera sees;
        default: the cell's starting world), with ``noise`` if given."""
        world = self.world_now(expected or self.world)
        state = rule_state(self.task, self.scene, world, thresholds or RuleThresholds())
        return noise.apply(state, self.task, trial) if noise else state

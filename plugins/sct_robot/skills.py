"""Skills: each plan step as arm-independent Cartesian waypoints and gripper commands.

``plan_motions`` checks the whole plan before anything moves: the plan is valid for the task,
every action has a skill, every object a body, each skill can be done where the bodies are (an
object to pick has nothing on it, a place to put it has room) and every waypoint is in the
workspace, within reach, and reachable by the arm (``reachable``, the backend's inverse
kinematics).  The first problem is a ``SkillError`` naming the step.  The waypoints follow the
bodies as the skills leave them (``World``), from the true initial world when one is given (a
plan made from a perceived state runs where the objects really are).

Waypoints: ``move`` (a straight line of the TCP to ``xyz``, the tool pointing down), ``grip``
(close the gripper on ``body``), ``release`` (open it).  Between places the TCP lifts to
``motion.travel`` above the highest body and comes down the last ``motion.approach`` straight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable, Sequence

from sct_validator import PlanValidator

from sct_sdk.errors import SctError
from sct_sdk.model import Plan, State, Step, Task

from .scene import XYZ, Scene
from .world import World, beside_spot, free_spot, grasp_offset, initial_world, resting_on, slide, top

Reachable = Callable[[XYZ], bool]


def format_xyz(xyz: Sequence[float]) -> str:
    """``(x, y, z)`` to the millimetre, for messages."""
    return "(" + ", ".join(f"{v:.3f}" for v in xyz) + ")"


class SkillError(SctError):
    """A plan step no skill can do here; ``step`` is 1-based."""

    tool_kind = "skill"

    def __init__(self, step: int, action: str, reason: str):
        super().__init__(f"step {step} {action}: {reason}")
        self.step, self.action, self.reason = step, action, reason


@dataclass(frozen=True)
class Waypoint:
    kind: str  # move | grip | release
    xyz: XYZ | None = None
    body: str | None = None

    def __str__(self) -> str:
        if self.kind == "move":
            assert self.xyz is not None
            return f"move to {format_xyz(self.xyz)}"
        return f"{self.kind} {self.body}"


@dataclass(frozen=True)
class StepMotion:
    """One plan step: its waypoints, the symbolic state it should leave and the world it should."""

    index: int  # 1-based
    action: str
    waypoints: tuple[Waypoint, ...]
    predicted: State
    world_after: World


def plan_motions(task: Task, plan: Plan, scene: Scene, world: World | None = None,
                 reachable: Reachable | None = None) -> list[StepMotion]:
    """The waypoints of every step of ``plan`` (see the module docstring)."""
    result = PlanValidator(task).validate(plan)
    if result.first_failure is not None:
        failure = result.first_failure
        raise SkillError(failure.index + 1, str(failure.action), failure.reason)
    world = world or initial_world(task, scene)
    tracked = set(scene.skills.tracked)
    motions = []
    for index, step in enumerate(plan.steps, start=1):
        doer = _Step(scene, world, step, index)
        waypoints, world = doer.run()
        for point in waypoints:
            if point.kind == "move":
                assert point.xyz is not None
                doer.check_target(point.xyz, reachable)
        after = result.states[index]
        world = replace(world, tracked=frozenset(a for a in after if a.predicate in tracked))
        motions.append(StepMotion(index, str(step), tuple(waypoints), after, world))
    return motions


class _Step:
    """One step's skill, done on a world."""

    def __init__(self, scene: Scene, world: World, step: Step, index: int):
        self.scene, self.world, self.step, self.index = scene, world, step, index
        skill = scene.skills.actions.get(step.name)
        if skill is None:
            self.fail(f"no skill for the action '{step.name}' in {scene.skills.source}")
        self.skill = skill.skill
        self.args = {arg: step.args[i] for arg, i in skill.args.items()}
        for name in self.args.values():
            if name not in scene.bodies:
                self.fail(f"'{name}' has no body in the scene {scene.source}")
        self.points: list[Waypoint] = []

    def fail(self, reason: str) -> None:
        raise SkillError(self.index, str(self.step), reason)

    def check_target(self, xyz: XYZ, reachable: Reachable | None) -> None:
        where = format_xyz(xyz)
        space = self.scene.workspace
        if not space.contains(xyz):
            self.fail(f"the target {where} is outside the workspace {list(space.low)}..{list(space.high)}")
        if math.dist(xyz, (0.0, 0.0, 0.0)) > self.scene.reach:
            self.fail(f"the target {where} is out of reach ({math.dist(xyz, (0, 0, 0)):.3f} m from the base; "
                      f"the arm reaches {self.scene.reach} m)")
        if reachable is not None and not reachable(xyz):
            self.fail(f"the target {where} has no inverse-kinematics solution with the tool pointing down")

    def run(self) -> tuple[list[Waypoint], World]:
        getattr(self, "do_" + self.skill.replace("-", "_"))(**self.args)
        return self.points, self.world

    # -- skills --------------------------------------------------------------------------------

    def do_pick(self, object: str) -> None:
        world = self.world
        if world.held is not None:
            self.fail(f"the gripper already holds '{world.held}'")
        above = [] if self.scene.bodies[object].role == "container" else resting_on(self.scene, world, object)
        if above:  # a container's contents ride along
            self.fail(f"'{object}' cannot be picked: '{above[0]}' stands on it")
        x, y, z = world.poses[object]
        self.go((x, y, z + grasp_offset(self.scene.bodies[object])))
        self.points.append(Waypoint("grip", body=object))
        self.world = replace(self.world, held=object)
        self.lift()

    def do_place(self, object: str, onto: str) -> None:
        self.holding(object)
        role = self.scene.bodies[onto].role
        if role == "object":
            carried = resting_on(self.scene, self.world, onto)
            if carried:
                self.fail(f"'{object}' cannot go on '{onto}': '{carried[0]}' stands on it")
            x, y, _ = self.world.poses[onto]
            spot: XYZ | None = (x, y, top(self.scene, self.world, onto) + self.scene.bodies[object].size[2] / 2)
        else:
            spot = free_spot(self.scene, self.world, object, onto)
            if spot is None:
                self.fail(f"there is no room for '{object}' on '{onto}'")
        assert spot is not None
        self.put(object, spot)

    def do_place_beside(self, object: str, beside: str, onto: str) -> None:
        self.holding(object)
        spot = beside_spot(self.scene, self.world, object, beside, onto)
        if spot is None:
            self.fail(f"there is no room for '{object}' beside '{beside}' on '{onto}' (its +y side)")
        assert spot is not None
        self.put(object, spot)

    def do_open(self, container: str) -> None:
        self.slide(container, 1.0)

    def do_close(self, container: str) -> None:
        self.slide(container, 0.0)

    def do_press(self, object: str) -> None:
        self.empty_hand()
        x, y, _ = self.world.poses[object]
        self.go((x, y, top(self.scene, self.world, object)))
        self.lift()

    def do_hover(self, object: str, over: str) -> None:
        self.holding(object)
        x, y, _ = self.world.poses[over]
        held = self.scene.bodies[object]
        centre = top(self.scene, self.world, over) + self.scene.motion.approach + held.size[2] / 2
        self.go((x, y, centre + grasp_offset(held)), approach=False)
        self.lift()

    # -- pieces --------------------------------------------------------------------------------

    def holding(self, object: str) -> None:
        if self.world.held != object:
            self.fail(f"the gripper holds {repr(self.world.held) if self.world.held else 'nothing'}, not '{object}'")

    def empty_hand(self) -> None:
        if self.world.held is not None:
            self.fail(f"the gripper holds '{self.world.held}'")

    def put(self, object: str, spot: XYZ) -> None:
        self.go((spot[0], spot[1], spot[2] + grasp_offset(self.scene.bodies[object])))
        self.points.append(Waypoint("release", body=object))
        self.world = self.world.moved({object: spot}, held=None)
        self.lift()

    def slide(self, container: str, fraction: float) -> None:
        self.empty_hand()
        body, world = self.scene.bodies[container], self.world
        pull = body.pull
        length = math.sqrt(sum(p * p for p in pull)) or 1.0
        reach = sum(abs(p / length) * s / 2 for p, s in zip(pull, body.size))  # centre to the face in the pull direction
        x, y, z = world.poses[container]
        handle = (x + pull[0] / length * reach, y + pull[1] / length * reach, top(self.scene, world, container))
        self.go(handle)
        self.points.append(Waypoint("grip", body=container))
        self.world = slide(self.scene, world, container, fraction)
        shift = [a - b for a, b in zip(self.world.poses[container], world.poses[container])]
        self.move((handle[0] + shift[0], handle[1] + shift[1], handle[2] + shift[2]))
        self.points.append(Waypoint("release", body=container))
        self.lift()

    def travel_height(self) -> float:
        scene, world = self.scene, self.world
        highest = max((top(scene, world, n) for n in world.poses if n != world.held), default=0.0)
        carried = scene.bodies[world.held].size[2] if world.held else 0.0
        return highest + carried + scene.motion.travel

    def go(self, target: XYZ, approach: bool = True) -> None:
        """Up to the travel height, across, and down to ``target`` (the last ``approach`` straight)."""
        height = self.travel_height()
        x, y, _ = self.world.tcp
        self.move((x, y, max(height, self.world.tcp[2])))
        self.move((target[0], target[1], max(height, self.world.tcp[2])))
        if approach:
            self.move((target[0], target[1], target[2] + self.scene.motion.approach))
        self.move(target)

    def lift(self) -> None:
        x, y, _ = self.world.tcp
        self.move((x, y, self.travel_height()))

    def move(self, xyz: XYZ) -> None:
        xyz = tuple(round(v, 6) for v in xyz)  # type: ignore[assignment]
        if self.world.tcp == xyz:
            return
        self.points.append(Waypoint("move", xyz))
        held = self.world.held
        delta = {}
        if held is not None:
            offset = grasp_offset(self.scene.bodies[held])
            delta = {name: _shifted(self.world.poses[name], self.world.tcp, xyz)
                     for name in [held, *resting_on(self.scene, self.world, held)]}
            delta[held] = (xyz[0], xyz[1], xyz[2] - offset)
        self.world = self.world.moved(delta, tcp=xyz)


def _shifted(pose: XYZ, old: XYZ, new: XYZ) -> XYZ:
    return (pose[0] + new[0] - old[0], pose[1] + new[1] - old[1], pose[2] + new[2] - old[2])


def describe(motions: Sequence[StepMotion]) -> list[str]:
    """One line per waypoint, ``step N (action): waypoint``: what a dry run prints."""
    return [f"step {m.index} {m.action}: {point}" for m in motions for point in m.waypoints]

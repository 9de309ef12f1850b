"""Scenes: the geometry a task's objects live in, from a TOML file plus the task itself.

A scene file gives the robot (reach, home), the workspace, the motion heights, and bodies:
fixtures (tables, furniture, platforms, stations: fixed support surfaces), containers (a drawer
or a box: a tray that holds what is put in it and slides open along ``pull``) and objects
(what the arm moves).  Every length is in metres, in the robot's base frame (base at the
origin, z up); a body's ``xyz`` is its centre.  A body the task names and the file does not is
made from the defaults: fixtures in rings around the robot, objects of ``object_size``.
Where each object starts comes from the task's initial atoms (``World``), never from the file.

    [workspace]
    low = [-0.1, -0.6, 0.0]
    high = [0.8, 0.6, 0.6]
    [bodies.table]
    role = "fixture"
    xyz = [0.5, 0.0, 0.01]
    size = [0.4, 0.8, 0.02]
    [bodies.drawer]
    role = "container"
    xyz = [0.45, 0.3, 0.03]      # closed
    size = [0.2, 0.2, 0.02]
    pull = [-0.12, 0.0, 0.0]     # open = xyz + pull
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from sct_sdk.configs import choice, from_mapping, read_config_file
from sct_sdk.errors import ConfigError, SctError
from sct_sdk.model import Task

from .skillmap import SkillMap, load_skill_map

XYZ = tuple[float, float, float]

#: colour words in object names and their RGBA (the VLM sees them; the rest are grey)
COLOURS = {
    "red": (0.85, 0.15, 0.15, 1.0), "green": (0.2, 0.7, 0.25, 1.0), "blue": (0.2, 0.35, 0.85, 1.0),
    "yellow": (0.95, 0.85, 0.2, 1.0), "pink": (0.95, 0.55, 0.7, 1.0), "grey": (0.55, 0.55, 0.55, 1.0),
    "gray": (0.55, 0.55, 0.55, 1.0), "white": (0.95, 0.95, 0.95, 1.0), "black": (0.1, 0.1, 0.1, 1.0),
    "orange": (0.95, 0.55, 0.15, 1.0), "purple": (0.55, 0.3, 0.75, 1.0), "brown": (0.55, 0.35, 0.2, 1.0),
}
FIXTURE_RGBA = (0.75, 0.62, 0.45, 1.0)
CONTAINER_RGBA = (0.45, 0.33, 0.22, 1.0)


@dataclass(frozen=True)
class Body:
    """One body of a scene.  ``xyz`` is fixed for fixtures and is a container's closed pose;
    objects start where the task's atoms put them."""

    name: str
    role: str = choice("object", "object", "fixture", "container")
    size: XYZ = (0.04, 0.04, 0.04)
    xyz: XYZ | None = None
    shape: str = choice("box", "box", "cylinder")
    rgba: tuple[float, ...] | None = None
    pull: XYZ = (-0.12, 0.0, 0.0)  # containers: from the closed pose to the open one
    slots: tuple[tuple[float, ...], ...] = ()  # support surfaces: (x, y) places, in order; else a grid

    def colour(self) -> tuple[float, ...]:
        if self.rgba is not None:
            return self.rgba
        if self.role == "fixture":
            return FIXTURE_RGBA
        if self.role == "container":
            return CONTAINER_RGBA
        return next((rgba for word, rgba in COLOURS.items() if word in self.name.lower().split("_")),
                    COLOURS["grey"])


@dataclass(frozen=True)
class Workspace:
    low: XYZ = (-0.85, -0.85, 0.0)
    high: XYZ = (0.85, 0.85, 0.7)

    def __post_init__(self) -> None:
        if len(self.low) != 3 or len(self.high) != 3 or any(a >= b for a, b in zip(self.low, self.high)):
            raise SctError(f"workspace: low {list(self.low)} must be below high {list(self.high)} on x, y and z")

    def contains(self, xyz: XYZ) -> bool:
        return all(a <= v <= b for a, v, b in zip(self.low, xyz, self.high))


@dataclass(frozen=True)
class RobotSpec:
    arm: str = choice("ur5e", "ur5e", "panda")
    reach: float = 0.85  # metres from the base to the TCP (UR5e: 850 mm)
    home: XYZ = (0.3, 0.0, 0.35)  # where the TCP waits


@dataclass(frozen=True)
class MotionSpec:
    travel: float = 0.12  # lifted this far above the highest body on the way between places
    approach: float = 0.06  # straight down the last this many metres to a grasp or a place
    gap: float = 0.03  # between objects placed side by side on a surface
    beside_gap: float = 0.01  # between an object aligned beside another and it
    object_size: XYZ = (0.04, 0.04, 0.04)
    fixture_size: XYZ = (0.24, 0.3, 0.02)


@dataclass(frozen=True)
class SceneFile:
    """The TOML layout (``bodies`` checked body by body into ``Body``)."""

    robot: RobotSpec = field(default_factory=RobotSpec)
    workspace: Workspace = field(default_factory=Workspace)
    motion: MotionSpec = field(default_factory=MotionSpec)
    bodies: dict = field(default_factory=dict)
    skills: str | None = None  # a skill map file, relative to the scene file


@dataclass(frozen=True)
class Scene:
    """A scene for one task: every body it names, the robot, the workspace, the skill map."""

    bodies: dict[str, Body]
    robot: RobotSpec
    workspace: Workspace
    motion: MotionSpec
    skills: SkillMap
    source: str = "<defaults>"

    @property
    def reach(self) -> float:
        return self.robot.reach

    @classmethod
    def for_task(cls, task: Task, path: str | Path | None = None) -> "Scene":
        """The scene of ``task``: the file ``path`` (or the built-in one of its domain, if any),
        completed with default bodies for what the task names and the file does not."""
        if path is None:
            builtin = resources.files("sct_robot").joinpath("scenes", f"{task.domain.name}.toml")
            path = Path(str(builtin)) if builtin.is_file() else None
        spec, source, base = (SceneFile(), "<defaults>", None) if path is None else _read(Path(path))
        skills = load_skill_map(task.domain, None if spec.skills is None else (base / spec.skills))
        bodies = {name: _body(name, value, f"{source}: bodies.{name}") for name, value in spec.bodies.items()}
        bodies = _complete(task, bodies, skills, spec.motion)
        return cls(bodies, spec.robot, spec.workspace, spec.motion, skills, source)

    @classmethod
    def of(cls, task: Task, scene: "Scene | str | Path | None") -> "Scene":
        """A ``scene`` option: a ``Scene`` as it is, else ``for_task(task, scene)``."""
        return scene if isinstance(scene, Scene) else cls.for_task(task, scene)


def _read(path: Path) -> tuple[SceneFile, str, Path]:
    data = read_config_file(path)
    try:
        spec = from_mapping(SceneFile, data)
    except SctError as exc:
        raise SctError(f"{path}: {exc}") from None
    return spec, str(path), path.parent


def _body(name: str, value: object, where: str) -> Body:
    if not isinstance(value, dict):
        raise SctError(f"{where}: expected a table of fields, got {value!r}")
    try:
        body = from_mapping(Body, {"name": name, **value})
    except ConfigError as exc:
        raise SctError(f"{where}.{exc.field}: {exc.detail}") from None
    for label, vector in (("size", body.size), ("xyz", body.xyz), ("pull", body.pull)):
        if vector is not None and len(vector) != 3:
            raise SctError(f"{where}.{label}: expected [x, y, z], got {list(vector)}")
    if any(s <= 0 for s in body.size):
        raise SctError(f"{where}.size: every side must be positive, got {list(body.size)}")
    if body.role != "object" and body.xyz is None:
        raise SctError(f"{where}.xyz: a {body.role} needs its place, xyz = [x, y, z]")
    return body


def _complete(task: Task, bodies: dict[str, Body], skills: SkillMap, motion: MotionSpec) -> dict[str, Body]:
    """The bodies of the file that ``task`` names, and a default body for each object it names
    and the file leaves out: objects of ``motion.object_size``, containers sized for their share
    of the objects and one more, fixtures for their loads (``_fixture_side``) in rings around
    the base."""
    roles = skills.roles(task)
    out = {name: body for name, body in bodies.items() if name in roles}
    for name, body in out.items():
        if body.role != roles[name]:
            raise SctError(f"scene body '{name}' is a {body.role}, but the task makes it a {roles[name]}")
    step = max(motion.object_size[:2]) + motion.gap
    counts = {role: sum(1 for r in roles.values() if r == role) for role in ("object", "container", "fixture")}
    for name, role in roles.items():
        if name not in out and role == "object":
            out[name] = Body(name, "object", motion.object_size)
        elif name not in out and role == "container":
            share = math.ceil(counts["object"] / counts["container"]) + 1
            side = math.ceil(math.sqrt(share)) * step + motion.gap
            out[name] = Body(name, "container", (side, side, 0.03), pull=(-side / 2, 0.0, 0.0))
    missing = [name for name, role in roles.items() if role == "fixture" and name not in out]
    sides = {name: _fixture_side(task, out, skills, motion, name) for name in missing}
    for name, xy in zip(missing, _ring_places(len(missing), max(sides.values(), default=0.0))):
        out[name] = Body(name, "fixture", (sides[name], sides[name], motion.fixture_size[2]),
                         (*xy, motion.fixture_size[2] / 2))
    return out


def _fixture_side(task: Task, bodies: dict[str, Body], skills: SkillMap, motion: MotionSpec, fixture: str) -> float:
    """A square side for ``fixture`` with room for the piles the initial state or the goal stands
    on it (whichever is more), two objects more, and 60 % to spare."""
    on = {rel for rel, r in skills.relations.items() if r.relation == "on"}
    loads = []
    for atoms in (task.problem.init, task.problem.goal.positive):
        bases = {a.args[0] for a in atoms if a.predicate in on and a.args[1] == fixture and a.args[0] in bodies}
        loads.append(sum((bodies[b].size[0] + motion.gap) * (bodies[b].size[1] + motion.gap) for b in bases))
    spare = 2 * (max(motion.object_size[:2]) + motion.gap) ** 2
    return max(motion.fixture_size[0], math.sqrt(1.6 * (max(loads) + spare)) + motion.gap)


def _ring_places(n: int, side: float) -> list[tuple[float, float]]:
    """``n`` places for square fixtures of ``side`` around the base: rings from 0.25 m + half a
    side out, each filled from straight ahead (+x) alternately to either side."""
    places: list[tuple[float, float]] = []
    radius = 0.25 + side / 2
    while len(places) < n:
        per_ring = max(1, int(2 * math.pi * radius / (side * 1.15)))
        angles = sorted((2 * math.pi * k / per_ring for k in range(per_ring)), key=lambda a: min(a, 2 * math.pi - a))
        places += [(round(radius * math.cos(a), 4), round(radius * math.sin(a), 4)) for a in angles]
        radius += side * 1.15
    return places[:n]

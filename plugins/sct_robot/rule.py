"""The ``rule`` perception backend (paper .tex 1452): a pure function from body poses and the
gripper to atoms.  ``on``: a body's bottom within ``z`` of a support's top, its centre over it
(on-table, above, in, mounted, ...); ``clear``: nothing rests on it; ``held``: the closed gripper
holds it; ``beside``: on the +y side of another at one level, at most ``beside`` between them;
``alone``: nothing beside it on any side; ``open``: slid at least ``open_fraction`` of its pull.
The task's known facts (types, fixed relations) and the world's tracked atoms are added."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Mapping

from sct_sdk.components import check_options
from sct_sdk.configs import from_mapping
from sct_sdk.errors import SctError
from sct_sdk.model import Atom, State, Task

from .noise import PerceptionNoise
from .scene import Scene
from .skillmap import Relation
from .vocabulary import known_facts
from .world import World, bottom, initial_world, support_of

if TYPE_CHECKING:
    from sct_sdk import Sct


@dataclass(frozen=True)
class RuleThresholds:
    """Metres, except ``open_fraction`` (of a container's pull)."""

    z: float = 0.01
    beside: float = 0.02
    open_fraction: float = 0.5

    @classmethod
    def of(cls, value: "RuleThresholds | Mapping[str, float] | None") -> "RuleThresholds":
        """A ``thresholds`` option: ``None`` (the defaults), a mapping of fields, or thresholds."""
        if value is None:
            return cls()
        if isinstance(value, Mapping):
            return from_mapping(cls, dict(value), "thresholds.")
        return value

    def __post_init__(self) -> None:
        for name in ("z", "beside", "open_fraction"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
                raise SctError(f"rule perception threshold '{name}': {value!r} is not a positive number")


def rule_state(task: Task, scene: Scene, world: World, thresholds: RuleThresholds = RuleThresholds()) -> State:
    """The atoms that hold in ``world`` by the rules of the module docstring."""
    roles = scene.skills.roles(task)
    robots = sorted(name for name, role in roles.items() if role == "robot")
    bodies = sorted(name for name in world.poses if scene.bodies[name].role != "fixture")
    supports = {name: support_of(scene, world, name, thresholds.z) for name in bodies}
    loaded = {s for s in supports.values() if s is not None and scene.bodies[s].role != "container"}
    neighbours = _neighbours(scene, world, bodies, thresholds.beside)
    tracked = world.tracked
    atoms: set[Atom] = set(known_facts(task)) | set(tracked)
    for predicate, relation in scene.skills.relations.items():
        kind = relation.relation
        if kind == "on":
            atoms.update(Atom(predicate, (name, s)) for name, s in supports.items()
                         if s is not None and roles.get(s, scene.bodies[s].role) in relation.support
                         and roles.get(name) in relation.args and _flag(relation, name, tracked))
        elif kind == "clear":
            atoms.update(Atom(predicate, (name,)) for name in bodies
                         if name not in loaded and roles.get(name) in relation.args)
        elif kind == "held" and world.held is not None:
            atoms.update(Atom(predicate, (world.held, r)) for r in robots)
        elif kind == "hand-free" and world.held is None:
            atoms.update(Atom(predicate, (r,)) for r in robots)
        elif kind == "beside":
            atoms.update(Atom(predicate, (a, b)) for a, b in neighbours)
        elif kind == "alone":
            crowded = {n for pair in _touching(scene, world, bodies, thresholds.beside) for n in pair}
            atoms.update(Atom(predicate, (name,)) for name in bodies
                         if name not in crowded and roles.get(name) in relation.args)
        elif kind in ("open", "closed"):
            for name in bodies:
                if scene.bodies[name].role == "container":
                    is_open = world.opened(scene, name) >= thresholds.open_fraction
                    if is_open == (kind == "open"):
                        atoms.add(Atom(predicate, (name,)))
    return frozenset(atoms)


def _flag(relation: Relation, name: str, tracked: frozenset[Atom]) -> bool:
    if relation.when is not None and Atom(relation.when, (name,)) not in tracked:
        return False
    return relation.unless is None or Atom(relation.unless, (name,)) not in tracked


def _level(scene: Scene, world: World, a: str, b: str) -> bool:
    return abs(bottom(scene, world, a) - bottom(scene, world, b)) <= 0.01


def _gap(scene: Scene, world: World, a: str, b: str, axis: int) -> float:
    """The distance between the faces of ``a`` and ``b`` along ``axis`` (negative: they overlap)."""
    size_a, size_b = scene.bodies[a].size[axis], scene.bodies[b].size[axis]
    return abs(world.poses[a][axis] - world.poses[b][axis]) - (size_a + size_b) / 2


def _neighbours(scene: Scene, world: World, bodies: list[str], reach: float) -> list[tuple[str, str]]:
    """(a, b): ``a`` stands on ``b``'s +y side, at most ``reach`` from it, the two at one level."""
    out = []
    for a in bodies:
        for b in bodies:
            if a == b or world.held in (a, b) or not _level(scene, world, a, b):
                continue
            if world.poses[a][1] > world.poses[b][1] and 0 <= _gap(scene, world, a, b, 1) + 1e-3 <= reach + 1e-3 \
                    and _gap(scene, world, a, b, 0) < 0:
                out.append((a, b))
    return out


def _touching(scene: Scene, world: World, bodies: list[str], reach: float) -> list[tuple[str, str]]:
    """Pairs side by side on any side, at most ``reach`` apart, at one level."""
    out = []
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:]:
            if world.held in (a, b) or not _level(scene, world, a, b):
                continue
            gx, gy = _gap(scene, world, a, b, 0), _gap(scene, world, a, b, 1)
            if (gx < 0 and gy <= reach + 1e-3) or (gy < 0 and gx <= reach + 1e-3):
                out.append((a, b))
    return out


class RulePerception:
    """The ``rule`` perception backend: options ``world`` (a ``World``, e.g. read from a simulator;
    default: the task's initial atoms laid out in the scene), ``scene`` (a path or a ``Scene``),
    ``thresholds`` (``RuleThresholds`` or a mapping), ``noise`` (``PerceptionNoise``) and ``trial``."""

    name = "rule"

    def __init__(self, sct: "Sct"):
        self.sct = sct

    def perceive(self, task: Task, *, world: World | None = None, scene: Any = None, thresholds: Any = None,
                 noise: PerceptionNoise | None = None, trial: int = 0, **options: Any) -> State:
        check_options("rule perception backend", options, ("world", "scene", "thresholds", "noise", "trial"))
        scene = Scene.of(task, scene)
        state = rule_state(task, scene, world or initial_world(task, scene), RuleThresholds.of(thresholds))
        return noise.apply(state, task, trial) if noise else state

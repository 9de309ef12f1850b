"""The geometric state of a scene: where each body is, what the gripper holds, where the TCP is,
and the tracked atoms no camera sees.  ``initial_world`` lays a task's initial atoms out in its
scene; ``free_spot`` finds where an object can stand on a surface."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterable, Mapping

from sct_sdk.errors import SctError
from sct_sdk.model import Atom, Task

from .scene import XYZ, Body, Scene

#: grasp this far below an object's top (or half its height, if that is less)
GRASP_DEPTH = 0.02
#: heights closer than this are one level (metres)
LEVEL = 1e-3
#: the spacing of the places tried on a surface without slots (metres)
LATTICE = 0.02


@dataclass(frozen=True)
class World:
    """``poses``: the centre of every body; ``anchors``: each container's closed pose."""

    poses: Mapping[str, XYZ]
    held: str | None
    tcp: XYZ
    tracked: frozenset[Atom]
    anchors: Mapping[str, XYZ]

    def moved(self, delta: Mapping[str, XYZ], slid: str | None = None, **fields: object) -> "World":
        """This world with the bodies in ``delta`` at their new poses (and other fields replaced).
        A container carried elsewhere takes its closed pose along; the one ``slid`` open or shut
        keeps it."""
        anchors = {name: _add(anchor, _sub(delta[name], self.poses[name]))
                   if name in delta and name != slid else anchor for name, anchor in self.anchors.items()}
        return replace(self, poses={**self.poses, **delta}, anchors=anchors, **fields)

    def opened(self, scene: Scene, container: str) -> float:
        """How far ``container`` is open: 0 at its closed pose, 1 at closed + pull."""
        pull = scene.bodies[container].pull
        shift = _sub(self.poses[container], self.anchors[container])
        return sum(a * b for a, b in zip(shift, pull)) / max(sum(p * p for p in pull), 1e-12)


def bottom(scene: Scene, world: World, name: str) -> float:
    return world.poses[name][2] - scene.bodies[name].size[2] / 2


def top(scene: Scene, world: World, name: str) -> float:
    return world.poses[name][2] + scene.bodies[name].size[2] / 2


def within(scene: Scene, world: World, xy: tuple[float, float], support: str) -> bool:
    """``xy`` is over ``support``'s footprint."""
    x, y, _ = world.poses[support]
    dx, dy, _ = scene.bodies[support].size
    return abs(xy[0] - x) <= dx / 2 + 1e-9 and abs(xy[1] - y) <= dy / 2 + 1e-9


def support_of(scene: Scene, world: World, name: str, tolerance: float) -> str | None:
    """The body ``name`` rests on (its bottom within ``tolerance`` of that body's top, its centre
    over it), the nearest one if several; ``None`` when held or resting on nothing."""
    if world.held == name:
        return None
    low = bottom(scene, world, name)
    xy = world.poses[name][:2]
    best = None
    for other in world.poses:
        if other == name:
            continue
        gap = abs(low - top(scene, world, other))
        if gap <= tolerance and within(scene, world, xy, other) and (best is None or gap < best[0]):
            best = (gap, other)
    return None if best is None else best[1]


def resting_on(scene: Scene, world: World, support: str, tolerance: float = LEVEL) -> list[str]:
    """The bodies that rest on ``support``, and those on them, and so on."""
    out: list[str] = []
    frontier = [support]
    while frontier:
        below = frontier.pop()
        for name in sorted(world.poses):
            if name not in out and support_of(scene, world, name, tolerance) == below:
                out.append(name)
                frontier.append(name)
    return out


def grasp_offset(body: Body) -> float:
    """From the body's centre up to the TCP when it is held."""
    return body.size[2] / 2 - min(GRASP_DEPTH, body.size[2] / 2)


def free_spot(scene: Scene, world: World, obj: str, support: str) -> XYZ | None:
    """Where ``obj`` can stand on the surface of ``support`` (a fixture or container), wholly on it
    and ``motion.gap`` clear of the bodies already there: its first free slot, or else the first
    free place of a 2 cm lattice, filled from the -y edge (centred in x), which keeps the rest of
    the surface in one piece."""
    body, surface = scene.bodies[obj], scene.bodies[support]
    z = top(scene, world, support) + body.size[2] / 2
    sx, sy, _ = world.poses[support]
    if surface.slots:
        shift = _sub(world.poses[support], surface.xyz or world.poses[support])
        candidates = [(x + shift[0], y + shift[1]) for x, y, *_ in surface.slots]
    else:
        nx = max(0, int((surface.size[0] - body.size[0]) / 2 // LATTICE))
        ny = max(0, int((surface.size[1] - body.size[1]) / 2 // LATTICE))
        grid = [(sx + i * LATTICE, sy + j * LATTICE) for i in range(-nx, nx + 1) for j in range(-ny, ny + 1)]
        candidates = sorted(grid, key=lambda p: (round(p[1], 9), round(abs(p[0] - sx), 9), p[0]))
    for x, y in candidates:
        spot = (x, y, z)
        if within(scene, world, spot[:2], support) and not _collides(scene, world, obj, spot, ignore=()):
            return spot
    return None


def beside_spot(scene: Scene, world: World, obj: str, anchor: str, support: str) -> XYZ | None:
    """Where ``obj`` stands next to ``anchor`` on its +y side, on ``support``; ``None`` if there is
    no room there."""
    body, other = scene.bodies[obj], scene.bodies[anchor]
    ax, ay, _ = world.poses[anchor]
    spot = (ax, ay + other.size[1] / 2 + scene.motion.beside_gap + body.size[1] / 2,
            top(scene, world, support) + body.size[2] / 2)
    if not within(scene, world, spot[:2], support) or _collides(scene, world, obj, spot, ignore=(anchor,)):
        return None
    return spot


def _collides(scene: Scene, world: World, obj: str, spot: XYZ, ignore: Iterable[str]) -> bool:
    """A body other than ``obj`` (and ``ignore``) overlaps ``obj`` at ``spot``, ``gap`` around.  A
    container takes the room it slides through: its closed and its open place."""
    size = scene.bodies[obj].size
    gap = scene.motion.gap * 0.99
    mine = _places(scene, obj, spot)
    for name, pose in world.poses.items():
        other = scene.bodies[name]
        if name == obj or name == world.held or name in ignore or other.role == "fixture":
            continue
        theirs = _places(scene, name, world.anchors.get(name, pose)) if other.role == "container" else [pose]
        for a in mine:
            for b in theirs:
                if abs(a[2] - b[2]) * 2 >= size[2] + other.size[2] - LEVEL:
                    continue  # not at the same height
                if (abs(a[0] - b[0]) * 2 < size[0] + other.size[0] + 2 * gap
                        and abs(a[1] - b[1]) * 2 < size[1] + other.size[1] + 2 * gap):
                    return True
    return False


def _places(scene: Scene, name: str, closed: XYZ) -> list[XYZ]:
    """Where ``name`` can be: ``closed``, and for a container ``closed`` + its pull too."""
    body = scene.bodies[name]
    return [closed, _add(closed, body.pull)] if body.role == "container" else [closed]


def initial_world(task: Task, scene: Scene) -> World:
    """The bodies of ``scene`` where the initial atoms of ``task`` put them."""
    skills = scene.skills
    init = task.problem.init
    on = {atom.args[0]: atom.args[1] for atom in init
          if (rel := skills.relations.get(atom.predicate)) is not None and rel.relation == "on"}
    beside = {atom.args[0]: atom.args[1] for atom in init
              if (rel := skills.relations.get(atom.predicate)) is not None and rel.relation == "beside"}
    held = next((atom.args[0] for atom in init
                 if (rel := skills.relations.get(atom.predicate)) is not None and rel.relation == "held"), None)
    opened = {atom.args[0] for atom in init
              if (rel := skills.relations.get(atom.predicate)) is not None and rel.relation == "open"}
    tracked = frozenset(atom for atom in init if atom.predicate in skills.tracked)
    poses: dict[str, XYZ] = {name: body.xyz for name, body in scene.bodies.items()
                             if body.xyz is not None and (body.role == "fixture" or name not in on)}
    world = World(poses, None, scene.robot.home, tracked, {})
    pending = [name for name, body in scene.bodies.items() if body.role != "fixture" and name not in poses]
    while pending:  # one beside a placed body first, so that its side is still free
        ready = sorted(n for n in pending if n in beside and beside[n] in world.poses and on.get(n) in world.poses)
        ready = ready or sorted((n for n in pending if n not in beside and (n == held or on.get(n) in world.poses)),
                                key=lambda n: (-scene.bodies[n].size[0] * scene.bodies[n].size[1], n))  # big first
        if not ready:
            name = pending[0]
            where = on.get(name)
            if where is None:
                raise SctError(f"the initial state puts '{name}' nowhere (no {', '.join(_on_predicates(scene))} "
                               f"atom and not held)")
            raise SctError(f"the initial state stacks '{name}' on '{where}', which stands nowhere (a cycle?)")
        world = _place_initially(scene, world, ready[0], on.get(ready[0]), beside.get(ready[0]), held)
        pending.remove(ready[0])
    anchors = {n: world.poses[n] for n, b in scene.bodies.items() if b.role == "container"}
    world = replace(world, anchors=anchors)
    for name in sorted(opened):
        world = slide(scene, world, name, 1.0)
    return world


def _place_initially(scene: Scene, world: World, name: str, support: str | None, anchor: str | None,
                     held: str | None) -> World:
    body = scene.bodies[name]
    if name == held:
        tcp = world.tcp
        return world.moved({name: (tcp[0], tcp[1], tcp[2] - grasp_offset(body))}, held=name)
    assert support is not None
    if anchor is not None:
        spot = beside_spot(scene, world, name, anchor, support)
        if spot is None:
            raise SctError(f"the scene has no room for '{name}' beside '{anchor}' on '{support}'")
    elif scene.bodies[support].role == "object":
        x, y, _ = world.poses[support]
        spot = (x, y, top(scene, world, support) + body.size[2] / 2)
    else:
        spot = free_spot(scene, world, name, support)
        if spot is None:
            raise SctError(f"the scene has no room for '{name}' on '{support}' "
                           f"(size {list(scene.bodies[support].size)}): make it larger or give it slots")
    return world.moved({name: spot})


def _slide(scene: Scene, world: World, container: str, fraction: float) -> dict[str, XYZ]:
    """The poses after ``container`` (and everything on it) slides to ``fraction`` open."""
    pull = scene.bodies[container].pull
    target = _add(world.anchors[container], tuple(p * fraction for p in pull))
    shift = _sub(target, world.poses[container])
    moved = [container, *resting_on(scene, world, container)]
    return {name: _add(world.poses[name], shift) for name in moved}


def slide(scene: Scene, world: World, container: str, fraction: float) -> World:
    """``world`` after ``container`` slides to ``fraction`` open (its contents riding along)."""
    return world.moved(_slide(scene, world, container, fraction), slid=container)


def _on_predicates(scene: Scene) -> list[str]:
    return [name for name, rel in scene.skills.relations.items() if rel.relation == "on"]


def _add(a: Iterable[float], b: Iterable[float]) -> XYZ:
    x, y, z = (p + q for p, q in zip(a, b))
    return (x, y, z)


def _sub(a: Iterable[float], b: Iterable[float]) -> XYZ:
    x, y, z = (p - q for p, q in zip(a, b))
    return (x, y, z)

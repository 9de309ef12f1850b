"""Reorganize Room tasks: put every household item where it belongs, some packed in containers.

Items stand in random piles on furniture or lie packed in containers; containers stand on
furniture, open or closed.  The goal gives every item a place (a piece of furniture or a
container), every container a piece of furniture and an open/closed state.  No goal stacks
items, so every item standing on another one is misplaced, and nothing is ever stacked on a
container.  Optimal length, in closed form:

``2 * |misplaced objects|`` (one lift and one place each, items and containers alike)
``+ sum over containers c of toggles(c)``, where ``toggles(c)`` is ``[c starts closed] +
[c must end closed]`` if an item goes into or out of ``c``, else ``[start state != goal state]``.

Every term counts distinct actions that any plan needs (packing and unpacking need ``c`` open),
so the sum is a lower bound; opening the containers first, moving each misplaced object straight
to its place (always possible: the objects on a misplaced item are misplaced too) and closing
last meets it.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from sct_sdk.model import Atom, Step

from .piles import ROBOT, PilesFamily, Scene, clear_objects, lift_step, pile_atoms, place_step, random_piles
from .vocabulary import HOUSEHOLD_FURNITURE, HOUSEHOLD_OBJECTS, pddl_name

#: household words that name containers the robot can open, pack and close.
CONTAINER_WORDS = (
    "basket", "bin", "box", "storagebox", "toybox", "craftbox", "sewingbox", "laundrybox",
    "storagecrate", "hamper", "cushionbox", "shelfbox", "supplybox", "documentbox", "lunchbox",
    "organizer", "storagebins", "laundrybaskets", "shoeboxes", "pillowbox",
)


@dataclass(frozen=True)
class Room:
    """Where things are: ``place[o]`` is a furniture name or, for packed items, a container."""

    place: dict[str, str]
    closed: frozenset[str]


def room_atoms(room: Room, furniture: list[str], containers: list[str]) -> set[Atom]:
    standing = {o: p for o, p in room.place.items() if p not in containers}
    atoms = pile_atoms(standing, furniture)
    packed = [o for o, c in room.place.items() if c in containers]
    atoms |= {Atom("in", (o, room.place[o])) for o in packed} | {Atom("top", (o,)) for o in packed}
    atoms |= {Atom("closed" if c in room.closed else "open", (c,)) for c in containers}
    return atoms


def optimal_length(init: Room, goal: Room, containers: list[str]) -> int:
    """The closed form of the module docstring."""
    misplaced = [o for o in init.place if init.place[o] != goal.place[o]]
    accessed = {init.place[o] for o in misplaced if init.place[o] in containers}
    accessed |= {goal.place[o] for o in misplaced if goal.place[o] in containers}
    toggles = 0
    for c in containers:
        if c in accessed:
            toggles += (c in init.closed) + (c in goal.closed)
        else:
            toggles += (c in init.closed) != (c in goal.closed)
    return 2 * len(misplaced) + toggles


def tidy_plan(init: Room, goal: Room, furniture: list[str], containers: list[str]) -> list[Step]:
    """Open what must be opened, move every misplaced object straight home, close."""
    place = dict(init.place)
    misplaced = [o for o in place if place[o] != goal.place[o]]
    accessed = {place[o] for o in misplaced if place[o] in containers}
    accessed |= {goal.place[o] for o in misplaced if goal.place[o] in containers}
    steps = [Step("open", (c, ROBOT)) for c in containers if c in init.closed and (c in accessed or c not in goal.closed)]
    while misplaced:
        standing = {o: p for o, p in place.items() if p not in containers}
        clear = set(clear_objects(standing))
        obj = next(o for o in misplaced if o in clear or place[o] in containers)
        src, dst = place[obj], goal.place[obj]
        steps.append(Step("unpack", (obj, src, ROBOT)) if src in containers else lift_step(obj, src, furniture, ROBOT))
        steps.append(Step("pack", (obj, dst, ROBOT)) if dst in containers else place_step(obj, dst, furniture, ROBOT))
        place[obj] = dst
        misplaced.remove(obj)
    is_open = {c for c in containers if c not in init.closed or c in accessed or c not in goal.closed}
    steps += [Step("close", (c, ROBOT)) for c in containers if c in goal.closed and c in is_open]
    return steps


@dataclass(frozen=True)
class RoomFamily(PilesFamily):
    name: str = "reorganize-room"
    kind = "room"

    def scene(self, rng: random.Random, target: int) -> Scene:
        containers = rng.sample(CONTAINER_WORDS, rng.randint(1, 3))
        n_items = max(1, min(30, round(target / rng.uniform(1.6, 2.4))))
        items = rng.sample([w for w in HOUSEHOLD_OBJECTS if w not in CONTAINER_WORDS], n_items)
        furniture = [pddl_name(f) for f in rng.sample(HOUSEHOLD_FURNITURE, rng.randint(3, 5))]
        init = self._room(rng, items, containers, furniture, packed=0.15)
        goal_place = {c: (rng.choice(furniture) if rng.random() < 0.4 else init.place[c]) for c in containers}
        for item in items:
            goal_place[item] = rng.choice(containers) if rng.random() < 0.35 else rng.choice(furniture)
        goal = Room(goal_place, frozenset(c for c in containers if rng.random() < 0.8))
        static = {Atom("furniture", (f,)) for f in furniture} | {Atom("obj", (o,)) for o in (*items, *containers)}
        static |= {Atom("item", (i,)) for i in items} | {Atom("container", (c,)) for c in containers}
        goal_atoms = {a for a in room_atoms(goal, furniture, containers) if a.predicate != "top"}  # implied: no goal stacks
        return Scene([*furniture, *containers, *items], static | room_atoms(init, furniture, containers), goal_atoms,
                     tidy_plan(init, goal, furniture, containers), optimal_length(init, goal, containers))

    @staticmethod
    def _room(rng: random.Random, items: list[str], containers: list[str], furniture: list[str],
              packed: float) -> Room:
        place = {c: rng.choice(furniture) for c in containers}
        loose = []
        for item in items:
            if rng.random() < packed:
                place[item] = rng.choice(containers)
            else:
                loose.append(item)
        place.update(random_piles(rng, loose, furniture, new_pile=rng.uniform(0.3, 0.7)))
        return Room({o: place[o] for o in (*containers, *items)}, frozenset(c for c in containers if rng.random() < 0.5))

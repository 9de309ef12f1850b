"""Objects standing in piles on furniture: the world every suite domain shares.

``support[o]`` is what object ``o`` stands on: a piece of furniture (a table) or another
object.  The paper's predicates describe it: ``(on-table o f)``, ``(above o1 o2)`` and
``(top o)`` for an object with nothing on it.  A *move* lifts a clear object (``pick-up`` from
furniture, ``unstack`` from an object) and places it (``put-down`` on furniture, ``stack`` on
an object): two actions with one robot arm.

:class:`PilesFamily` is the base of the task families of the unseen suites set in this world.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import random
from dataclasses import dataclass
from typing import ClassVar, Iterable, Mapping, Sequence

from sct_sdk.model import Atom, Plan, Step
from sct_sdk.suites import CertifiedTask

from .tasks import make_problem

#: the robot arm of the unseen suites' problems.
ROBOT = "robot"


def pile_atoms(support: Mapping[str, str], furniture: Iterable[str]) -> set[Atom]:
    """``on-table``/``above`` for every object and ``top`` for each one nothing stands on."""
    tables = set(furniture)
    atoms = set()
    for obj, below in support.items():
        atoms.add(Atom("on-table", (obj, below)) if below in tables else Atom("above", (obj, below)))
    carrying = set(support.values())
    atoms.update(Atom("top", (obj,)) for obj in support if obj not in carrying)
    return atoms


def clear_objects(support: Mapping[str, str]) -> list[str]:
    """Objects with nothing on them, in ``support``'s order."""
    carrying = set(support.values())
    return [o for o in support if o not in carrying]


def lift_step(obj: str, below: str, furniture: Iterable[str], robot: str) -> Step:
    """The action that lifts ``obj`` off ``below``."""
    if below in set(furniture):
        return Step("pick-up", (obj, below, robot))
    return Step("unstack", (obj, below, robot))


def place_step(obj: str, onto: str, furniture: Iterable[str], robot: str) -> Step:
    """The action that places the held ``obj`` onto ``onto``."""
    if onto in set(furniture):
        return Step("put-down", (obj, onto, robot))
    return Step("stack", (obj, onto, robot))


def move(support: dict[str, str], obj: str, onto: str, furniture: Iterable[str], robot: str = ROBOT) -> list[Step]:
    """Lift ``obj`` and place it onto ``onto`` (two actions); ``support`` records the move."""
    steps = [lift_step(obj, support[obj], furniture, robot), place_step(obj, onto, furniture, robot)]
    support[obj] = onto
    return steps


def random_piles(rng: random.Random, objects: Sequence[str], furniture: Sequence[str],
                 new_pile: float = 0.5) -> dict[str, str]:
    """Objects dealt in a random order: each starts a new pile (on random furniture) with
    probability ``new_pile`` (always for the first), else lands on top of a random pile."""
    order = list(objects)
    rng.shuffle(order)
    tops: list[str] = []
    support: dict[str, str] = {}
    for obj in order:
        if not tops or rng.random() < new_pile:
            support[obj] = rng.choice(list(furniture))
            tops.append(obj)
        else:
            k = rng.randrange(len(tops))
            support[obj] = tops[k]
            tops[k] = obj
    return {o: support[o] for o in objects}


def objects_above(support: Mapping[str, str], obj: str) -> list[str]:
    """The objects standing (directly or higher up) on ``obj``, lowest first."""
    on_top = {below: o for o, below in support.items()}
    out = []
    while obj in on_top:
        obj = on_top[obj]
        out.append(obj)
    return out


@dataclass(frozen=True)
class Scene:
    """A drawn task of a :class:`PilesFamily`: its objects (besides the robot), initial and goal
    atoms (besides ``(robot robot)`` and ``(hand_free robot)``), an optimal plan, and the
    closed-form optimal length the plan must have."""

    objects: list[str]
    init: set[Atom]
    goal: set[Atom]
    plan: list[Step]
    optimal: int


@dataclass(frozen=True)
class PilesFamily(ABC):
    """A ``TaskFamily`` of one robot arm and objects in piles, certified by a closed form.

    A subclass sets ``kind`` (the problem's name before a suite names it, and the certificate
    ``closed-form:<kind>``) and draws a :class:`Scene`; the domain is ``name`` (``<name>.pddl``).
    """

    name: str
    min_length: int = 1
    max_length: int = 80
    list_objects: str = "name"
    kind: ClassVar[str]

    @property
    def domain_file(self) -> str:
        return f"{self.name}.pddl"

    @abstractmethod
    def scene(self, rng: random.Random, target: int) -> Scene:
        """A random scene whose optimal length is near ``target``."""

    def draw(self, rng: random.Random, target: int) -> CertifiedTask:
        scene = self.scene(rng, target)
        hand = Atom("hand_free", (ROBOT,))
        init = scene.init | {Atom("robot", (ROBOT,)), hand}
        problem = make_problem(self.kind, self.name, [ROBOT, *scene.objects], init, scene.goal | {hand})
        assert len(scene.plan) == scene.optimal
        return CertifiedTask(self.name, problem, Plan(tuple(scene.plan)), f"closed-form:{self.kind}")

"""Prepare Experiment tasks: retrieve the needed equipment onto the platform and set it up.

Equipment lies in random piles on lab furniture (some pieces possibly on the platform already).
The goal names the required pieces: each stands directly on the experiment bench with nothing on
it and is ready.  Optimal length, in closed form:

``2 * |required pieces not standing on the platform|`` (lift + put down)
``+ |required pieces not ready|`` (one ``set-up`` each)
``+ 2 * |other pieces standing, at any height, on a required piece|`` (each must be lifted away).

The three kinds of actions are distinct, so the sum is a lower bound; retrieving required pieces
top-down (putting the others down on storage furniture) meets it.  A required piece that stands
on another piece counts as "not standing on the platform".
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from sct_sdk.model import Atom, Step

from .piles import ROBOT, PilesFamily, Scene, move, objects_above, pile_atoms, random_piles
from .vocabulary import LAB_FURNITURE, LAB_OBJECTS, pddl_name

PLATFORM = pddl_name("experiment bench")


def optimal_length(support: dict[str, str], required: list[str]) -> int:
    """The closed form of the module docstring (nothing is ready initially)."""
    need = set(required)
    blockers = {o for r in required for o in objects_above(support, r) if o not in need}
    return 2 * sum(support[r] != PLATFORM for r in required) + len(required) + 2 * len(blockers)


def retrieval_plan(support: dict[str, str], required: list[str], furniture: list[str]) -> list[Step]:
    """Clear each required piece top-down, bring it to the platform and set it up."""
    support = dict(support)
    need = set(required)
    storage = [f for f in furniture if f != PLATFORM]
    steps: list[Step] = []
    for piece in required:
        for above in reversed(objects_above(support, piece)):
            steps += move(support, above, PLATFORM if above in need else storage[0], furniture)
        if support[piece] != PLATFORM:
            steps += move(support, piece, PLATFORM, furniture)
    steps += [Step("set-up", (piece, PLATFORM, ROBOT)) for piece in required]
    return steps


@dataclass(frozen=True)
class LabFamily(PilesFamily):
    name: str = "prepare-experiment"
    kind = "experiment"

    def scene(self, rng: random.Random, target: int) -> Scene:
        k = max(1, min(20, round(target / rng.uniform(2.8, 3.8))))
        others = rng.randint(1, max(1, min(10, target // 4)))
        pieces = rng.sample(LAB_OBJECTS, k + others)
        required = pieces[:k]
        furniture = [PLATFORM, *(pddl_name(f) for f in rng.sample([f for f in LAB_FURNITURE if pddl_name(f) != PLATFORM], 3))]
        storage_bias = furniture[1:] * 3 + [PLATFORM]  # most equipment starts in storage
        support = random_piles(rng, pieces, storage_bias, new_pile=rng.uniform(0.25, 0.6))
        init = {Atom("platform", (PLATFORM,))} | {Atom("furniture", (f,)) for f in furniture}
        init |= {Atom("equipment", (e,)) for e in pieces} | pile_atoms(support, furniture)
        goal = set()
        for piece in required:
            goal |= {Atom("on-table", (piece, PLATFORM)), Atom("top", (piece,)), Atom("ready", (piece,))}
        return Scene([*furniture, *pieces], init, goal, retrieval_plan(support, required, furniture),
                     optimal_length(support, required))

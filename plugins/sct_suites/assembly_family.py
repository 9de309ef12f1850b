"""Machine Parts Assembly tasks: dig parts out of piles and assemble them in the required order.

Parts ``p1..pk`` (the assembly order) and distractor parts lie in random piles on factory
furniture; the goal mounts ``p1`` on the assembly station and assembles each ``p(j+1)`` onto
``pj``.  The optimum has a closed form.  Let ``S`` be the distractors standing (at any height)
on some assembly part, together with the assembly parts standing on an *earlier* assembly part.
Then the optimal length is ``2k + 2|S|``:

- lower bound: each assembly part needs a lift and its final mount/assemble; a part of ``S``
  must be lifted before the part under it, when it cannot be installed yet (installing is in
  order and installed parts never move), so it is placed somewhere and lifted again later
  (assembly parts) or at least moved once (distractors);
- upper bound: install ``p1..pk`` in order, first putting everything on ``pj`` down on free
  furniture; every part of ``S`` is set aside once and nothing else is.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from sct_sdk.model import Atom, Step

from .piles import ROBOT, PilesFamily, Scene, lift_step, move, objects_above, pile_atoms, random_piles
from .vocabulary import FACTORY_FURNITURE, FACTORY_OBJECTS, pddl_name

STATION = pddl_name("assembly table")


def set_aside(support: dict[str, str], order: list[str]) -> set[str]:
    """The parts ``S`` of the module docstring."""
    rank = {p: i for i, p in enumerate(order)}
    out: set[str] = set()
    for part in order:
        for above in objects_above(support, part):
            if above not in rank or rank[above] > rank[part]:
                out.add(above)
    return out


def assembly_plan(support: dict[str, str], order: list[str], furniture: list[str]) -> list[Step]:
    """The optimal plan of the upper-bound argument."""
    support = dict(support)
    storage = [f for f in furniture if f != STATION]
    steps: list[Step] = []
    for j, part in enumerate(order):
        for above in reversed(objects_above(support, part)):
            steps += move(support, above, storage[0], furniture)
        steps.append(lift_step(part, support[part], furniture, ROBOT))
        if j == 0:
            steps.append(Step("mount", (part, STATION, ROBOT)))
        else:
            steps.append(Step("assemble", (part, order[j - 1], ROBOT)))
        del support[part]
    return steps


@dataclass(frozen=True)
class AssemblyFamily(PilesFamily):
    name: str = "machine-parts-assembly"
    min_length: int = 2
    kind = "assembly"

    def scene(self, rng: random.Random, target: int) -> Scene:
        k = max(1, min(20, round(target / rng.uniform(2.4, 3.4))))
        distractors = rng.randint(0, max(0, min(8, target // 6)))
        parts = rng.sample(FACTORY_OBJECTS, k + distractors)
        order = parts[:k]
        storage = [pddl_name(f) for f in rng.sample([f for f in FACTORY_FURNITURE if pddl_name(f) != STATION], 3)]
        furniture = [STATION, *storage]
        support = random_piles(rng, parts, storage, new_pile=rng.uniform(0.25, 0.6))
        init = {Atom("station", (STATION,))} | {Atom("furniture", (f,)) for f in furniture}
        init |= {Atom("part", (p,)) for p in parts} | pile_atoms(support, furniture)
        goal = {Atom("mounted", (order[0], STATION))} | {Atom("assembled", (order[j], order[j - 1])) for j in range(1, k)}
        return Scene([*furniture, *parts], init, goal, assembly_plan(support, order, furniture),
                     2 * k + 2 * len(set_aside(support, order)))

"""Blocksworld task families: stack, unstack, reorder (domain ``blocksworld``) and align.

Object names carry the integers of the paper's list format: the robot is ``r0`` (0), the table
``t1`` (1) and the blocks ``b2``, ``b3``, ... (2, 3, ...), so ``[unstack, 3, 7, 0]`` is
``(unstack b3 b7 r0)``.  Goals are complete: every block's support, every ``top`` and
``(hand_free r0)``; optimal lengths come from ``blocks_optimal`` (two actions per move).
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Sequence

from sct_sdk.model import Atom, Plan, Problem, Step
from sct_sdk.suites import CertifiedTask

from .blocks_optimal import TABLE, Move, SearchBudgetExceeded, optimal_moves, well_placed
from .piles import lift_step, pile_atoms, place_step
from .tasks import make_problem

ROBOT = "r0"
TABLE_NAME = "t1"
#: the most blocks a Blocksworld task uses (a 31-block stack is 60 actions).
MAX_BLOCKS = 31


def block_name(index: int) -> str:
    """Block ``index`` (0-based) as a PDDL name: ``b2`` for 0 (integers 0 and 1 are robot and table)."""
    return f"b{index + 2}"


def random_towers(rng: random.Random, n: int, new_tower: float = 0.4) -> list[int]:
    """A random configuration of ``n`` blocks: ``below[b]`` is a block or ``TABLE``
    (``new_tower``: the chance that a block starts a tower of its own; 0: one tower)."""
    order = list(range(n))
    rng.shuffle(order)
    below = [TABLE] * n
    tops: list[int] = []
    for b in order:
        if not tops or rng.random() < new_tower:
            tops.append(b)
        else:
            k = rng.randrange(len(tops))
            below[b] = tops[k]
            tops[k] = b
    return below


def _support(below: Sequence[int]) -> dict[str, str]:
    return {block_name(b): (TABLE_NAME if d == TABLE else block_name(d)) for b, d in enumerate(below)}


def blocks_problem(name: str, domain_name: str, init: Sequence[int], goal: Sequence[int],
                   extra_goal: Sequence[Atom] = ()) -> Problem:
    """The PDDL problem: static type facts, the initial piles, and the complete goal."""
    blocks = [block_name(b) for b in range(len(init))]
    static = {Atom("robot", (ROBOT,)), Atom("table", (TABLE_NAME,))} | {Atom("obj", (b,)) for b in blocks}
    hand = Atom("hand_free", (ROBOT,))
    init_atoms = static | {hand} | pile_atoms(_support(init), [TABLE_NAME])
    goal_atoms = pile_atoms(_support(goal), [TABLE_NAME]) | {hand} | set(extra_goal)
    return make_problem(name, domain_name, [ROBOT, TABLE_NAME, *blocks], init_atoms, goal_atoms)


def moves_to_steps(init: Sequence[int], moves: Sequence[Move],
                   while_holding: dict[int, list[Step]] | None = None) -> list[Step]:
    """The actions of ``moves``; ``while_holding[b]`` is inserted the first time ``b`` is held."""
    pending = dict(while_holding or {})
    below = list(init)
    steps: list[Step] = []
    for b, d in moves:
        src = TABLE_NAME if below[b] == TABLE else block_name(below[b])
        dst = TABLE_NAME if d == TABLE else block_name(d)
        steps.append(lift_step(block_name(b), src, [TABLE_NAME], ROBOT))
        steps += pending.pop(b, [])
        steps.append(place_step(block_name(b), dst, [TABLE_NAME], ROBOT))
        below[b] = d
    return steps


@dataclass(frozen=True)
class BlocksFamily:
    """Stack, unstack, reorder or gather tasks in the ``blocksworld`` domain.

    ``gather``: random towers (not all blocks on the table) into one tower: the bottom-up
    tower building of ``stack`` from many more starting points than a table of blocks (3-5
    blocks admit 150 stack tasks and over 150,000 gather tasks), as training data.

    ``blocks=(lo, hi)``: every task has a number of blocks drawn uniformly from ``lo..hi`` and
    random configurations of the family's kind, whatever the target length (a suite with the
    ``natural`` distribution then sees every optimal length such tasks have); without it the
    number of blocks follows the target length.
    """

    name: str  # "stack", "unstack", "reorder" or "gather"
    domain_file: str = "blocksworld.pddl"
    min_length: int = 2
    max_length: int = 2 * (MAX_BLOCKS - 1)
    list_objects: str = "int"
    blocks: tuple[int, int] | None = None

    def configurations(self, rng: random.Random, target: int) -> tuple[list[int], list[int]]:
        """Initial and goal configurations aimed at ``target`` actions."""
        if self.blocks is not None:
            return self._sized(rng, rng.randint(*self.blocks))
        moves = max(1, target // 2)
        if self.name == "stack":  # table blocks -> one tower: 2 (n - 1) actions
            n = min(MAX_BLOCKS, moves + 1)
            order = list(range(n))
            rng.shuffle(order)
            goal = [TABLE] * n
            for lower, upper in zip(order, order[1:]):
                goal[upper] = lower
            return [TABLE] * n, goal
        if self.name == "unstack":  # towers -> table: 2 * (blocks not on the table) actions
            towers = rng.randint(1, max(1, min(moves, 5)))
            n = min(MAX_BLOCKS, moves + towers)
            order = list(range(n))
            rng.shuffle(order)
            cuts = sorted(rng.sample(range(1, n), towers - 1)) if towers > 1 else []
            init = [TABLE] * n
            for lo, hi in zip([0, *cuts], [*cuts, n]):
                for lower, upper in zip(order[lo:hi], order[lo + 1:hi]):
                    init[upper] = lower
            return init, [TABLE] * n
        n = max(2, min(MAX_BLOCKS, moves + rng.randint(-2, 1)))
        if self.name == "gather":
            return _not_on_table(rng, n), random_towers(rng, n, new_tower=0.0)
        return random_towers(rng, n), random_towers(rng, n)

    def _sized(self, rng: random.Random, n: int) -> tuple[list[int], list[int]]:
        """Random configurations of ``n`` blocks of this family's kind (init and goal differ)."""
        while True:
            if self.name == "stack":
                init, goal = [TABLE] * n, random_towers(rng, n, new_tower=0.0)
            elif self.name == "unstack":
                init, goal = random_towers(rng, n), [TABLE] * n
            elif self.name == "gather":
                init, goal = _not_on_table(rng, n), random_towers(rng, n, new_tower=0.0)
            else:
                init, goal = random_towers(rng, n), random_towers(rng, n)
            if init != goal:
                return init, goal

    def draw(self, rng: random.Random, target: int) -> CertifiedTask:
        while True:
            init, goal = self.configurations(rng, target)
            moves = _optimal_or_none(init, goal)
            if moves is not None:
                break
        problem = blocks_problem(f"bw-{self.name}", "blocksworld", init, goal)
        return CertifiedTask(self.name, problem, Plan(tuple(moves_to_steps(init, moves))), "gupta-nau")


@dataclass(frozen=True)
class AlignFamily:
    """Reorder tasks of ``blocksworld-align`` whose goal also asks for ``(aligned x y)`` facts.

    Each ``y`` stands on the table in the initial and the goal configuration, so it is well
    placed and the plans of ``blocks_optimal`` never move it; each ``x`` is a misplaced block,
    which every plan moves.  ``rotate x y`` fits in while ``x`` is held the first time, so the optimum is
    ``2 * optimal moves + number of aligned goals`` (moves reach the goal configuration; each
    aligned fact needs its own rotate).
    """

    name: str = "align"
    domain_file: str = "blocksworld-align.pddl"
    min_length: int = 3
    max_length: int = 2 * MAX_BLOCKS + 3
    list_objects: str = "int"

    def draw(self, rng: random.Random, target: int) -> CertifiedTask:
        while True:
            aligns = rng.randint(1, 3)
            n = max(3, min(MAX_BLOCKS, (target - aligns) // 2 + rng.randint(-2, 1)))
            init, goal = random_towers(rng, n), random_towers(rng, n)
            bases = [b for b in range(n) if init[b] == TABLE]
            for y in rng.sample(bases, min(len(bases), rng.randint(1, 2))):
                _put_on_table(goal, y)
            wp = well_placed(init, goal)
            ys = [b for b in range(n) if wp[b] and init[b] == TABLE]
            xs = [b for b in range(n) if not wp[b]]
            pairs = [(x, y) for x in xs for y in ys]
            moves = _optimal_or_none(init, goal) if pairs else None
            if moves is not None:
                break
        chosen = sorted(rng.sample(pairs, min(aligns, len(pairs))))
        rotates: dict[int, list[Step]] = {}
        for x, y in chosen:
            rotates.setdefault(x, []).append(Step("rotate", (block_name(x), block_name(y), TABLE_NAME, ROBOT)))
        extra = [Atom("aligned", (block_name(x), block_name(y))) for x, y in chosen]
        problem = blocks_problem("bw-align", "blocksworld-align", init, goal, extra)
        return CertifiedTask(self.name, problem, Plan(tuple(moves_to_steps(init, moves, rotates))), "gupta-nau+rotates")


def _not_on_table(rng: random.Random, n: int) -> list[int]:
    """Random towers of ``n`` blocks, at least one block on another (not a stack task's start)."""
    while True:
        below = random_towers(rng, n)
        if any(d != TABLE for d in below):
            return below


def _optimal_or_none(init: list[int], goal: list[int]) -> list[Move] | None:
    """Optimal moves, or ``None`` for the rare pair whose deadlock search exceeds its budget
    (the family then draws another pair)."""
    try:
        return optimal_moves(init, goal)
    except SearchBudgetExceeded:
        return None


def _put_on_table(goal: list[int], y: int) -> None:
    """Take ``y`` out of its goal tower (what stood on it drops onto its support) onto the table."""
    for b, d in enumerate(goal):
        if d == y:
            goal[b] = goal[y]
    goal[y] = TABLE

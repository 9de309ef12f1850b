"""Exact minimum-move Blocksworld solver for fully specified goals (Gupta & Nau's characterisation).

Blocks are ``0..n-1``; ``below[b]`` is the block ``b`` stands on, or ``TABLE``.  A *move* takes a
clear block to the table or onto another clear block; with one robot arm every move is two
actions (pick-up/unstack, then put-down/stack), so an optimal plan has ``2 * moves`` actions.

The method rests on three facts about the move version of Blocksworld with a complete goal
(Gupta & Nau, "On the complexity of blocks-world planning", AIJ 56, 1992):

1. a block is *well placed* when it stands on its goal support and that support is the table or
   a well-placed block; some optimal plan never moves a well-placed block;
2. a *constructive* move takes a clear misplaced block onto its goal support when that support
   is the table or a clear well-placed block; when one exists, some optimal plan starts with it;
3. when none exists (a deadlock), some optimal plan starts by moving a clear misplaced block to
   the table.

So the optimum is ``misplaced + min number of deadlock-breaking table moves``; the solver applies
constructive moves greedily and searches (depth-first, memoised, with branch and bound) only over
which block breaks each deadlock.  ``tests/test_suites_optimal.py`` checks it against breadth-first
search over every pair of configurations up to five blocks and on random larger ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

TABLE = -1

#: One move: (block, destination block or TABLE).
Move = tuple[int, int]


class SearchBudgetExceeded(Exception):
    """The deadlock search needed more nodes than allowed."""


def well_placed(below: Sequence[int], goal: Sequence[int]) -> list[bool]:
    """Per block: is it well placed (on its goal support, which is table or well placed)?"""
    n = len(below)
    state = [None] * n  # None: unknown
    for start in range(n):
        chain = []
        b = start
        while b != TABLE and state[b] is None:
            chain.append(b)
            b = below[b]
        ok = True if b == TABLE else state[b]
        for c in reversed(chain):
            ok = bool(ok and below[c] == goal[c])
            state[c] = ok
    return state  # type: ignore[return-value]


def clear_blocks(below: Sequence[int]) -> list[bool]:
    clear = [True] * len(below)
    for b in below:
        if b != TABLE:
            clear[b] = False
    return clear


def misplaced_count(below: Sequence[int], goal: Sequence[int]) -> int:
    return sum(not w for w in well_placed(below, goal))


def _constructive_closure(below: list[int], goal: Sequence[int], moves: list[Move]) -> None:
    """Apply constructive moves (fact 2) until none is left; ``below`` and ``moves`` change."""
    progress = True
    while progress:
        progress = False
        wp = well_placed(below, goal)
        clear = clear_blocks(below)
        for b in range(len(below)):
            if wp[b] or not clear[b]:
                continue
            d = goal[b]
            if d == TABLE or (clear[d] and wp[d]):
                below[b] = d
                moves.append((b, d))
                progress = True
                break


@dataclass
class _Search:
    goal: Sequence[int]
    node_budget: int
    nodes: int = 0

    def __post_init__(self) -> None:
        #: configuration -> (an optimal continuation, its deadlock-breaking moves)
        self.memo: dict[tuple[int, ...], tuple[list[Move], int]] = {}
        self.lower: dict[tuple[int, ...], int] = {}

    def solve(self, below: list[int], bound: int) -> list[Move] | None:
        """Moves to the goal with at most ``bound`` deadlock-breaking moves, or ``None``."""
        moves: list[Move] = []
        below = list(below)
        _constructive_closure(below, self.goal, moves)
        key = tuple(below)
        if key == tuple(self.goal):
            return moves
        if key in self.memo:
            best, extra = self.memo[key]
            return moves + best if extra <= bound else None
        if bound <= 0 or self.lower.get(key, 0) > bound:
            return None
        self.nodes += 1
        if self.nodes > self.node_budget:
            raise SearchBudgetExceeded(f"more than {self.node_budget} deadlock nodes")
        wp = well_placed(below, self.goal)
        clear = clear_blocks(below)
        best: list[Move] | None = None
        best_extra = bound
        for b in range(len(below)):
            if wp[b] or not clear[b] or below[b] == TABLE:
                continue
            child = list(below)
            child[b] = TABLE
            rest = self.solve(child, best_extra - 1)
            if rest is not None:
                extra = len(rest) - misplaced_count(child, self.goal) + 1
                if best is None or extra < best_extra:
                    best, best_extra = [(b, TABLE), *rest], extra
                    if extra == 1:
                        break  # one table move is the least any deadlock needs
        if best is None:
            self.lower[key] = max(self.lower.get(key, 0), bound + 1)
            return None
        self.memo[key] = (best, best_extra)
        return moves + best


def optimal_moves(below: Sequence[int], goal: Sequence[int], node_budget: int = 200_000) -> list[Move]:
    """A minimum-length move sequence from ``below`` to ``goal`` (both complete configurations).

    Raises ``SearchBudgetExceeded`` when the deadlock search would need more than
    ``node_budget`` nodes (rare: large instances with many interlocked deadlocks).
    """
    if len(below) != len(goal):
        raise ValueError("initial and goal configurations differ in size")
    search = _Search(goal, node_budget)
    bound = 0
    while True:
        moves = search.solve(list(below), bound)
        if moves is not None:
            return moves
        bound += 1
        if bound > len(below):  # every block moved twice is always enough
            raise AssertionError("no plan within the trivial bound: inconsistent configuration")


def apply_moves(below: Sequence[int], moves: Sequence[Move]) -> list[int]:
    """Replay ``moves`` (checking each is legal); the final configuration."""
    state = list(below)
    for b, d in moves:
        clear = clear_blocks(state)
        if not clear[b] or (d != TABLE and (not clear[d] or d == b)):
            raise ValueError(f"illegal move of block {b} onto {d}")
        state[b] = d
    return state

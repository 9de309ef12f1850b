"""The search space: every stored state once, with the parent pointer that first reached it."""

from __future__ import annotations

from dataclasses import dataclass, field

from .limits import LimitReached


@dataclass
class SearchSpace:
    """States by id (``bits[id]``), how each was reached, its heuristic value, and dead ends."""

    bits: list[int] = field(default_factory=list)
    parent: list[int] = field(default_factory=list)
    parent_op: list[int] = field(default_factory=list)
    h: list[float | None] = field(default_factory=list)
    ids: dict[int, int] = field(default_factory=dict)
    #: (state id, reason) of every state the search gave up as a dead end.
    dead_ends: list[tuple[int, str]] = field(default_factory=list)

    def add(self, state: int, parent: int, op: int) -> int:
        sid = len(self.bits)
        self.ids[state] = sid
        self.bits.append(state)
        self.parent.append(parent)
        self.parent_op.append(op)
        self.h.append(None)
        return sid

    def path(self, sid: int) -> list[int]:
        """State ids from the initial state (id 0) to ``sid``."""
        out = [sid]
        while sid:
            sid = self.parent[sid]
            out.append(sid)
        out.reverse()
        return out

    def operators(self, path: list[int]) -> list[int]:
        return [self.parent_op[s] for s in path[1:]]


@dataclass
class Outcome:
    """What one search run found: the goal state id (None when none) and its counters."""

    space: SearchSpace
    goal: int | None
    expanded: int
    generated: int
    #: set when a limit stopped the search before it finished
    stopped: LimitReached | None = None
    #: the plan's operators, where the planner already shortened it (else made from the path)
    plan: list[int] | None = None

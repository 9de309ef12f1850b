"""The LM-cut heuristic (Helmert & Domshlak 2009): admissible, far tighter than hmax.

Repeat until hmax of the goal is 0: compute hmax under the remaining costs and each
operator's precondition choice (its costliest precondition); the *goal zone* is what reaches
the goal through zero-cost justification edges; the operators leading from the region before
the zone into it form a cut, i.e. an action landmark.  Its cheapest remaining cost is added
to h and taken off every operator of the cut.
"""

from __future__ import annotations

from heapq import heappop, heappush

from sct_sdk.grounding import CompiledTask

from .heuristics import INFINITY, RelaxedExploration


class LmCut:
    """``lmcut(state)``: the LM-cut value of a bitset state (``inf`` when relaxed-unsolvable)."""

    def __init__(self, task: CompiledTask, relaxed: RelaxedExploration):
        self.task, self.relaxed = task, relaxed
        n_facts = len(relaxed.required_by)
        self.start_fact, self.goal_fact = n_facts, n_facts + 1
        # operators without preconditions hang off an artificial start fact; an artificial
        # goal operator needs every goal fact and adds the artificial goal fact
        self.pre = [p or (self.start_fact,) for p in relaxed.pre] + [tuple(relaxed.goal_facts)]
        self.add = list(relaxed.add) + [(self.goal_fact,)]
        self.cost = list(relaxed.cost) + [0.0]
        self.required_by: list[list[int]] = [[] for _ in range(n_facts + 2)]
        self.achievers: list[list[int]] = [[] for _ in range(n_facts + 2)]
        for o, pre in enumerate(self.pre):
            for f in pre:
                self.required_by[f].append(o)
        for o, adds in enumerate(self.add):
            for f in adds:
                self.achievers[f].append(o)
        self.evaluations = 0

    def __call__(self, state: int) -> float:
        self.evaluations += 1
        if self.task.is_goal(state):
            return 0.0
        init = self.relaxed.facts(state) + [self.start_fact]
        cost = self.cost[:]
        h = 0.0
        while True:
            dist, choice = self._hmax(init, cost)
            if dist[self.goal_fact] == INFINITY:
                return INFINITY
            if dist[self.goal_fact] == 0:
                return h
            cut = self._cut(init, cost, choice)
            m = min(cost[o] for o in cut)
            h += m
            for o in cut:
                cost[o] -= m

    def _hmax(self, init: list[int], cost: list[float]) -> tuple[list[float], list[int]]:
        """hmax of every fact and each reached operator's precondition choice (-1: unreached)."""
        dist = [INFINITY] * len(self.required_by)
        choice = [-1] * len(self.pre)
        unsat = [len(p) for p in self.pre]
        heap = [(0.0, f) for f in init]
        for f in init:
            dist[f] = 0.0
        done = [False] * len(dist)
        add, required_by = self.add, self.required_by
        while heap:
            d, f = heappop(heap)
            if done[f]:
                continue
            done[f] = True
            if f == self.goal_fact:
                break
            for o in required_by[f]:
                unsat[o] -= 1
                if not unsat[o]:
                    choice[o] = f  # the last precondition reached is a costliest one
                    c = d + cost[o]
                    for b in add[o]:
                        if c < dist[b]:
                            dist[b] = c
                            heappush(heap, (c, b))
        return dist, choice

    def _cut(self, init: list[int], cost: list[float], choice: list[int]) -> list[int]:
        """The operators from the region the state reaches into the goal zone."""
        in_zone = [False] * len(self.required_by)
        in_zone[self.goal_fact] = True
        stack = [self.goal_fact]
        while stack:
            f = stack.pop()
            for o in self.achievers[f]:
                p = choice[o]
                if p >= 0 and cost[o] == 0 and not in_zone[p]:
                    in_zone[p] = True
                    stack.append(p)
        reached = [False] * len(self.required_by)
        cut: dict[int, None] = {}
        stack = [f for f in init if not in_zone[f]]
        for f in stack:
            reached[f] = True
        while stack:
            f = stack.pop()
            for o in self.required_by[f]:
                if choice[o] != f:
                    continue
                for b in self.add[o]:
                    if in_zone[b]:
                        cut[o] = None
                    elif not reached[b]:
                        reached[b] = True
                        stack.append(b)
        return list(cut)

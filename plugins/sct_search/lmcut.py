"""The LM-cut heuristic (Helmert & Domshlak 2009): admissible, far tighter than hmax.

Repeat until hmax of the goal is 0: compute hmax under the remaining costs and each
operator's precondition choice (its costliest precondition); the *goal zone* is what reaches
the goal through zero-cost justification edges; the operators leading from the region before
the zone into it form a cut, i.e. an action landmark.  Its cheapest remaining cost is added
to h and taken off every operator of the cut.

On an ADL task it runs over :class:`RelaxedExploration`'s relaxed operators, changed so the
relaxation stays admissible (a real plan maps to a relaxed plan of at most its cost):
axioms and negated axioms cost 0; an operator with conditional effects pays its cost in its
unconditional part, which also adds a fresh fact "applied", and each conditional effect is
a pseudo-operator of cost 0 that needs that fact (besides the operator's precondition and
the effect's condition).  Charging each effect the operator's cost instead would count one
application several times over (the effects are separate operators in the relaxation), as
Fast Downward avoids by refusing conditional effects in LM-cut.  Negated derived conditions
over-approximated by the exploration are dropped, which only lowers the value.  So A* with
LM-cut stays optimal on ADL tasks, and 0 is returned only in states whose relaxed goal
holds at cost 0 (possibly a non-goal state: still admissible).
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
        n_facts += 2
        if relaxed.conditional_of is not None:  # ADL: see the module docstring
            applied: dict[int, int] = {}
            for r, op in enumerate(relaxed.conditional_of):
                if op >= 0:
                    if op not in applied:
                        applied[op] = n_facts
                        n_facts += 1
                    self.pre[r] = tuple(relaxed.pre[r]) + (applied[op],)
                    self.cost[r] = 0.0
            for r, op in enumerate(relaxed.unconditional_of):
                if op in applied:
                    self.add[r] = tuple(relaxed.add[r]) + (applied[op],)
        self.required_by: list[list[int]] = [[] for _ in range(n_facts)]
        self.achievers: list[list[int]] = [[] for _ in range(n_facts)]
        for o, pre in enumerate(self.pre):
            for f in pre:
                self.required_by[f].append(o)
        for o, adds in enumerate(self.add):
            for f in adds:
                self.achievers[f].append(o)
        self._no_dist = [INFINITY] * n_facts
        self._no_choice = [-1] * len(self.pre)
        self._unsat = [len(p) for p in self.pre]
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
        """hmax of every fact and each reached operator's precondition choice (-1: unreached).

        The exploration runs to the end, past the goal (as Fast Downward's): the goal zone may
        hold facts costlier than the goal, reached by zero-cost operators, and an achiever of
        a zone fact left unexplored would be missing from the cut, which is then no landmark
        and the sum can exceed the optimal cost."""
        dist = self._no_dist[:]
        choice = self._no_choice[:]
        unsat = self._unsat[:]
        heap = [(0.0, f) for f in init]  # ascending facts: a heap already
        for f in init:
            dist[f] = 0.0
        add, required_by = self.add, self.required_by
        while heap:
            d, f = heappop(heap)
            if d > dist[f]:
                continue  # stale: f was queued again at a lower cost (never at the same)
            for o in required_by[f]:
                u = unsat[o] - 1
                unsat[o] = u
                if not u:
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
        achievers, add, required_by = self.achievers, self.add, self.required_by
        while stack:
            f = stack.pop()
            for o in achievers[f]:
                if not cost[o]:
                    p = choice[o]
                    if p >= 0 and not in_zone[p]:
                        in_zone[p] = True
                        stack.append(p)
        reached = [False] * len(self.required_by)
        cut: dict[int, None] = {}
        stack = [f for f in init if not in_zone[f]]
        for f in stack:
            reached[f] = True
        while stack:
            f = stack.pop()
            for o in required_by[f]:
                if choice[o] != f:
                    continue
                for b in add[o]:
                    if in_zone[b]:
                        cut[o] = None
                    elif not reached[b]:
                        reached[b] = True
                        stack.append(b)
        return list(cut)

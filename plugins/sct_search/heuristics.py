"""Delete-relaxation heuristics over a compiled task, by counter-based relaxed exploration.

Each operator keeps a counter of unreached preconditions; reaching an atom decrements the
counters of the operators that need it, and an operator fires when its counter hits zero.
The per-call state is a few list copies (C speed) plus the atoms actually reached; the
exploration stops as soon as every goal atom is reached.  Operators with the same relaxed
preconditions and effects are explored once.

``ff`` and the first-achiever exploration of the landmarks run in the C extension
``_relaxed`` when it is built (see :mod:`.native`), with results identical to this module's
Python code, which is the fallback.

Atoms that occur negated (in a negative precondition or goal) get a complementary "not"
fact, true where the atom is false and added by the operators that delete the atom, as
Fast Downward's translator does; negative goals and preconditions are then relaxed like
positive ones instead of being ignored.
"""

from __future__ import annotations

import heapq
import math
from functools import cached_property

from sct_sdk.grounding import CompiledTask

from .native import relaxed_module

INFINITY = math.inf
#: the integer distance of a fact not reached (yet) in hFF's exploration
UNREACHED = 1 << 62
_PRE_WEIGHT = 1 << 40
#: relaxed-plan levels are capped here (as the C extension's 32-bit field)
_MAX_LEVEL = (1 << 31) - 1


class BitLister:
    """Bit positions of an int via its bytes and a table per byte position (no per-bit loop).

    Table rows are filled on first use, so building a lister for a large task costs nothing.
    """

    _BYTE_BITS = tuple(tuple(i for i in range(8) if b >> i & 1) for b in range(256))

    def __init__(self, n_bits: int):
        self.n_bytes = max(1, (n_bits + 7) // 8)
        self.table: list[list[tuple[int, ...] | None]] = [[None] * 256 for _ in range(self.n_bytes)]

    def __call__(self, state: int) -> list[int]:
        out: list[int] = []
        table = self.table
        for j, b in enumerate(state.to_bytes(self.n_bytes, "little")):
            if b:
                bits = table[j][b]
                if bits is None:
                    bits = table[j][b] = tuple(8 * j + i for i in self._BYTE_BITS[b])
                out += bits
        return out


def _bits(state: int) -> list[int]:
    out = []
    while state:
        low = state & -state
        out.append(low.bit_length() - 1)
        state ^= low
    return out


class RelaxedExploration:
    """hFF with helpful actions (unit costs, hadd supporters) and hmax (action costs)."""

    def __init__(self, task: CompiledTask):
        self.task = task
        n = len(task.atoms)
        negated_mask = task.goal_neg
        for mask in task.neg:
            negated_mask |= mask
        negated = _bits(negated_mask)
        not_fact = {a: n + k for k, a in enumerate(negated)}
        #: (bit of the atom, index of its "not" fact)
        self.negated = [(1 << a, not_fact[a]) for a in negated]
        size = n + len(negated)
        # Relaxed operators: operators with the same relaxed preconditions and effects are one
        # (they differ in deletes or static arguments only), with the cheapest cost.
        self.pre: list[tuple[int, ...]] = []
        self.add: list[tuple[int, ...]] = []
        self.cost: list[float] = []
        #: per relaxed operator: the task's operators it stands for, in operator order
        self.members: list[list[int]] = []
        index: dict[tuple, int] = {}
        for o, p in enumerate(task.pre_atoms):
            pre, add = p, task.add_atoms[o]  # sorted, without repeats (compile_task's)
            key = (pre, add)
            if negated_mask:
                if task.neg[o]:
                    pre += tuple(not_fact[a] for a in _bits(task.neg[o]))
                if task.delete[o] & negated_mask:
                    add += tuple(not_fact[d] for d in _bits(task.delete[o] & negated_mask))
                key = (tuple(sorted(set(pre))), tuple(sorted(set(add))))
            r = index.get(key)
            if r is None:
                r = index[key] = len(self.pre)
                self.pre.append(pre)
                self.add.append(add)
                self.cost.append(task.cost[o])
                self.members.append([])
            self.members[r].append(o)
            self.cost[r] = min(self.cost[r], task.cost[o])
        required_by: list[list[int]] = [[] for _ in range(size)]
        for o, pre in enumerate(self.pre):
            for p in pre:
                required_by[p].append(o)
        self.required_by = required_by
        self._unsat = [len(p) for p in self.pre]
        self._list_bits = BitLister(n)
        self._free_ops = [o for o, p in enumerate(self.pre) if not p]
        self._unreached = [UNREACHED] * size
        self.goal_facts = _bits(task.goal_pos) + [not_fact[a] for a in _bits(task.goal_neg)]
        self._is_goal = [False] * size
        for g in self.goal_facts:
            self._is_goal[g] = True
        self._supporter = [0] * size
        self._op_mark = [0] * len(self.pre)
        self._atom_mark = [0] * size
        self._stamp = 0
        self.evaluations = 0
        #: after :meth:`ff`: the operators of the relaxed plan that apply in the evaluated state.
        self.preferred: list[int] = []
        #: after :meth:`ff`: the relaxed plan's (relaxed) operators by level: the distance of
        #: the fact each supports, then the order the extraction marked them.
        self.relaxed_plan: list[int] = []
        native = relaxed_module()
        #: the C extension's exploration over the same relaxed operators; None: pure Python
        self.native = None if native is None else native.Exploration(
            n, [(a, not_fact[a]) for a in negated], self.pre, self.add, self.members, self.goal_facts)

    def facts(self, state: int) -> list[int]:
        """The relaxed facts true in ``state``: its atoms and the "not" facts of false atoms."""
        facts = self._list_bits(state)
        facts += [k for bit, k in self.negated if not state & bit]
        return facts

    def ff(self, state: int) -> float:
        """The FF heuristic (relaxed plan length); sets :attr:`preferred` (helpful actions).

        Best supporters come from hadd with unit costs (as Fast Downward's hFF), explored with
        a bucket queue: integer costs need no heap.
        """
        self.evaluations += 1
        if self.native is not None:
            packed = state.to_bytes(self._list_bits.n_bytes, "little")
            h, self.preferred, self.relaxed_plan = self.native.ff(packed)
            return h
        return self._ff_python(state)

    @cached_property
    def _python_tables(self) -> tuple[list, list, list[int]]:
        """The pure-Python hFF's tables (the C extension has its own): per fact, (operator,
        adds) of the operators it alone enables, and the other operators requiring it; per
        operator, -_PRE_WEIGHT per precondition: each reached one adds _PRE_WEIGHT plus its
        cost, so the value turns non-negative, equal to hadd's sum, with the last one."""
        pre, add = self.pre, self.add
        single = [tuple((o, add[o]) for o in ops if len(pre[o]) == 1) for ops in self.required_by]
        multi = [tuple(o for o in ops if len(pre[o]) > 1) for ops in self.required_by]
        return single, multi, [-_PRE_WEIGHT * len(p) for p in pre]

    def _ff_python(self, state: int) -> float:
        self.preferred, self.relaxed_plan = [], []
        if self.task.is_goal(state):
            return 0
        single, multi, pending = self._python_tables
        is_goal, add_atoms = self._is_goal, self.add
        dist = self._unreached[:]
        pending = pending[:]
        supporter = self._supporter
        goals_left = len(self.goal_facts)
        buckets = [self.facts(state)]
        for a in buckets[0]:
            dist[a] = 0
        for o in self._free_ops:
            for b in add_atoms[o]:
                if dist[b] > 1:
                    dist[b] = 1
                    supporter[b] = o
                    if len(buckets) < 2:
                        buckets.append([])
                    buckets[1].append(b)
        cost = 0
        while cost < len(buckets):
            bucket = buckets[cost]
            while bucket:
                a = bucket.pop()  # last in, first out within a bucket, as Fast Downward's queue
                if dist[a] != cost:
                    continue  # stale: a fact is queued again only when its cost drops
                if is_goal[a]:
                    goals_left -= 1
                    if not goals_left:
                        return self._extract(state, dist)
                nxt = cost + 1
                if single[a]:
                    if len(buckets) <= nxt:
                        buckets.append([])
                    target = buckets[nxt]
                    for o, adds in single[a]:
                        for b in adds:
                            if nxt < dist[b]:
                                dist[b] = nxt
                                supporter[b] = o
                                target.append(b)
                step = cost + _PRE_WEIGHT
                for o in multi[a]:
                    total = pending[o] + step
                    pending[o] = total
                    if total >= 0:  # the last precondition: total is the sum of their costs
                        total += 1
                        for b in add_atoms[o]:
                            if total < dist[b]:
                                dist[b] = total
                                supporter[b] = o
                                while len(buckets) <= total:
                                    buckets.append([])
                                buckets[total].append(b)
            cost += 1
        return INFINITY

    def _extract(self, state: int, dist: list[int]) -> int:
        """Mark the relaxed plan backwards from the goals; count it, collect helpful actions
        and list its operators by level."""
        self._stamp += 1
        stamp, op_mark, atom_mark = self._stamp, self._op_mark, self._atom_mark
        supporter, pre_atoms = self._supporter, self.pre
        stack = [g for g in self.goal_facts if dist[g] > 0]
        for g in stack:
            atom_mark[g] = stamp
        h = 0
        preferred, levels = self.preferred, []
        while stack:
            f = stack.pop()
            o = supporter[f]
            if op_mark[o] == stamp:
                continue
            op_mark[o] = stamp
            levels.append((min(dist[f], _MAX_LEVEL), h, o))
            h += 1
            applicable = True
            for p in pre_atoms[o]:
                if dist[p] > 0:
                    applicable = False
                    if atom_mark[p] != stamp:
                        atom_mark[p] = stamp
                        stack.append(p)
            if applicable:
                preferred.extend(self.members[o])
        preferred.sort()
        levels.sort()
        self.relaxed_plan = [o for _, _, o in levels]
        return h

    def hmax(self, state: int) -> float:
        """The (admissible) hmax heuristic with action costs, by Dijkstra over atoms."""
        self.evaluations += 1
        task, is_goal = self.task, self._is_goal
        if task.is_goal(state):
            return 0
        goals_left = len(self.goal_facts)  # each is counted down when popped, true ones at 0
        dist = [INFINITY] * len(self._unreached)
        unsat = self._unsat[:]
        cost, add_atoms, required_by = self.cost, self.add, self.required_by
        heap = [(0.0, a) for a in self.facts(state)]
        for _, a in heap:
            dist[a] = 0.0
        for o in self._free_ops:
            for b in add_atoms[o]:
                if cost[o] < dist[b]:
                    dist[b] = cost[o]
                    heapq.heappush(heap, (cost[o], b))
        done = self._atom_mark
        self._stamp += 1
        stamp = self._stamp
        pop, push = heapq.heappop, heapq.heappush
        while heap:
            d, a = pop(heap)
            if done[a] == stamp:
                continue
            done[a] = stamp
            if is_goal[a]:
                goals_left -= 1
                if not goals_left:
                    return d
            for o in required_by[a]:
                u = unsat[o] - 1
                unsat[o] = u
                if not u:
                    c = d + cost[o]
                    for b in add_atoms[o]:
                        if c < dist[b]:
                            dist[b] = c
                            push(heap, (c, b))
        return INFINITY

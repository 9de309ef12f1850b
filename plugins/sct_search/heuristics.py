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

ADL tasks (conditional effects, derived atoms) are explored over their STRIPS view
:attr:`CompiledTask.relaxed`: each operator's unconditional part, one pseudo-operator per
conditional effect (the operator's preconditions and the effect's condition) and one per
ground axiom.  On top of that view:

- axioms cost 0 (in hadd's best supporters and in hmax), everything else as in STRIPS;
- a derived atom that occurs negated gets a "not" fact too (true where the atom is false),
  achieved by *negated axioms*: ``not d`` needs, for every rule ``d :- body``, one literal of
  the body false, i.e. one auxiliary fact per rule (reached by the complement of any of its
  literals) and one rule joining them, all of cost 0 -- linear in the rules, as Fast
  Downward's translator does it but without multiplying out a DNF.  A derived atom of a
  recursive stratum (or one whose negation needs one) is over-approximated instead: its
  negation is dropped from every condition (always reachable), as ``relaxed`` drops it;
- hFF counts each real operator once however many of its relaxed operators (its
  unconditional part, its conditional effects) the relaxed plan holds, and axioms not at all
  -- Fast Downward's count; it under-counts when one effect needs the operator applied again
  later.  hFF is 0 exactly in goal states: where only the over-approximation makes the
  relaxed goal true at once in a non-goal state, it is 1;
- helpful actions are the real operators of the relaxed plan's relaxed operators that apply
  in the state (axioms have none), sorted and without repeats.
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
#: an operator's pending value reaches this with its last precondition (hadd sums stay below)
_FIRES = -(_PRE_WEIGHT >> 1)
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
    """hFF with helpful actions (unit costs, hadd supporters) and hmax (action costs).

    For an ADL task the exploration runs over its relaxed view (see the module docstring);
    :attr:`members`, :attr:`preferred` and the operators to apply are then still the task's
    real operators.
    """

    def __init__(self, task: CompiledTask):
        self.task = task
        self.strips = task.is_strips
        #: ADL only (None for STRIPS), per relaxed operator: hadd's step (0 for axioms, else 1),
        #: the real operator hFF counts it as (-1: an axiom, not counted), and for LM-cut the
        #: real operator whose unconditional part / conditional effect it is (-1: neither)
        self.step: list[int] | None = None
        self.group: list[int] | None = None
        self.unconditional_of: list[int] | None = None
        self.conditional_of: list[int] | None = None
        #: auxiliary facts (after atoms and "not" facts; true in no state): negated axioms' own
        self.n_extra = 0
        n = len(task.atoms)
        # Relaxed operators: operators with the same relaxed preconditions and effects are one
        # (they differ in deletes or static arguments only), with the cheapest cost.
        self.pre: list[tuple[int, ...]] = []
        self.add: list[tuple[int, ...]] = []
        self.cost: list[float] = []
        #: per relaxed operator: the task's operators it stands for, in operator order
        self.members: list[list[int]] = []
        if not self.strips:
            negated, not_fact, goal_facts = self._adl_operators(task)
        else:
            negated_mask = task.goal_neg
            for mask in task.neg:
                negated_mask |= mask
            negated = _bits(negated_mask)
            not_fact = {a: n + k for k, a in enumerate(negated)}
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
            goal_facts = _bits(task.goal_pos) + [not_fact[a] for a in _bits(task.goal_neg)]
        #: (bit of the atom, index of its "not" fact)
        self.negated = [(1 << a, not_fact[a]) for a in negated]
        size = n + len(negated) + self.n_extra
        required_by: list[list[int]] = [[] for _ in range(size)]
        for o, pre in enumerate(self.pre):
            for p in pre:
                required_by[p].append(o)
        self.required_by = required_by
        self._unsat = [len(p) for p in self.pre]
        self._list_bits = BitLister(n)
        self._free_ops = [o for o, p in enumerate(self.pre) if not p]
        self._free_step = [1 if self.step is None else self.step[o] for o in self._free_ops]
        self._unreached = [UNREACHED] * size
        self.goal_facts = goal_facts
        self._is_goal = [False] * size
        for g in self.goal_facts:
            self._is_goal[g] = True
        self._supporter = [0] * size
        self._op_mark = [0] * len(self.pre)
        self._atom_mark = [0] * size
        self._group_mark = [0] * (max(self.group, default=-1) + 1 if self.group is not None else 0)
        self._stamp = 0
        self.evaluations = 0
        #: after :meth:`ff`: the operators of the relaxed plan that apply in the evaluated state.
        self.preferred: list[int] = []
        #: after :meth:`ff`: the relaxed plan's (relaxed) operators by level: the distance of
        #: the fact each supports, then the order the extraction marked them.
        self.relaxed_plan: list[int] = []
        native = self._native_module = relaxed_module()
        #: the C extension's exploration over the same relaxed operators; None: pure Python
        self.native = None if native is None else native.Exploration(
            n, [(a, not_fact[a]) for a in negated], self.pre, self.add, self.members, self.goal_facts,
            self.n_extra, self.step, self.group)

    @cached_property
    def native_successors(self):
        """The C extension's successor generator over the task's real operators, with the
        STRIPS relaxed-plan lookahead (:mod:`.lookahead`) by :attr:`members`; None where hFF
        runs in Python.  Both give the Python code's results."""
        if self.native is None:
            return None
        task = self.task
        return self._native_module.Successors(
            len(task.atoms), task.pre_atoms, task.neg, task.add_atoms, task.delete, self.members)

    def ff_packed(self, state: int, packed: bytes) -> float:
        """:meth:`ff` of ``state`` given also as little-endian bytes (the native path's input)."""
        self.evaluations += 1
        h, self.preferred, self.relaxed_plan = self.native.ff(packed)
        return h if self.strips else self._adl_result(state, h)

    def _adl_operators(self, task: CompiledTask) -> tuple[list[int], dict[int, int], list[int]]:
        """Fill the relaxed operators of an ADL task (see the module docstring); return its
        negated atoms (derived ones included), their "not" facts and the goal facts."""
        view = task.relaxed
        n, n_ops, derived = len(task.atoms), task.n_operators, task.derived_mask
        origin = view.relaxed_origin
        # the view's negative conditions with the derived atoms it drops (same operator order)
        full_neg = list(task.neg)
        for op, effects in enumerate(task.conditional):
            full_neg += [task.neg[op] | cond_neg for _, cond_neg, _, _ in effects]
        rules_of: dict[int, list[tuple[int, int]]] = {}
        recursive = 0
        for layer in task.axiom_layers:
            for body, body_neg, head in layer.rules:
                full_neg.append(body_neg)
                rules_of.setdefault(head.bit_length() - 1, []).append((body, body_neg))
                if layer.recursive:
                    recursive |= head
        if len(full_neg) != len(view.pre):
            raise AssertionError("the relaxed view's operators are not in the documented order")
        # per derived atom whose negation is modelled: per rule, the complements of its body's
        # literals (an atom a as a >= 0, the negation of a as ~a); None: over-approximated
        negation: dict[int, list[tuple[int, ...]] | None] = {}

        def negate(d: int) -> list[tuple[int, ...]] | None:
            if d in negation:
                return negation[d]
            negation[d] = None  # also what a (never stratified) cycle gets
            if recursive >> d & 1:
                return None
            conjuncts = []
            for body, body_neg in rules_of.get(d, ()):
                lits = []
                for a in _bits(body):
                    if derived >> a & 1 and negate(a) is None:
                        break  # "not a" is always reachable: so is this rule's falsity
                    lits.append(~a)
                else:
                    lits += _bits(body_neg)
                    conjuncts.append(tuple(sorted(set(lits))))
            if conjuncts:  # else d never holds, or its negation is always reachable
                negation[d] = conjuncts
            return negation[d]

        wanted = task.goal_neg
        for mask in full_neg:
            wanted |= mask
        negated_mask = wanted & ~derived
        todo = [d for d in _bits(wanted & derived) if negate(d) is not None]
        while todo:
            d = todo.pop()
            if negated_mask >> d & 1:
                continue
            negated_mask |= 1 << d
            for conjunct in negation[d]:
                for lit in conjunct:
                    if lit < 0:
                        a = ~lit
                        if not derived >> a & 1:
                            negated_mask |= 1 << a
                        elif not negated_mask >> a & 1:
                            todo.append(a)
        negated = _bits(negated_mask)
        not_fact = {a: n + k for k, a in enumerate(negated)}
        first_aux = n + len(negated)
        ops: list[tuple[tuple[int, ...], tuple[int, ...], float, object, int]] = []
        for r, pre_atoms in enumerate(view.pre_atoms):
            pre = pre_atoms + tuple(not_fact[a] for a in _bits(full_neg[r] & negated_mask))
            add = view.add_atoms[r] + tuple(not_fact[a] for a in _bits(view.delete[r] & negated_mask))
            o = origin[r]
            tag = ("axiom" if o < 0 else ("effect", o) if r >= n_ops
                   else ("op", o) if task.conditional and task.conditional[o] else None)
            ops.append((pre, add, view.cost[r], tag, o))

        def fact(lit: int) -> int:
            return lit if lit >= 0 else not_fact[~lit]

        for d in negated:
            conjuncts = negation.get(d) if derived >> d & 1 else None
            if conjuncts is None or not all(conjuncts):
                continue  # a non-derived atom, or a rule with an empty body: d always holds
            join = []
            for conjunct in conjuncts:
                if len(conjunct) == 1:
                    join.append(fact(conjunct[0]))
                    continue
                aux = first_aux + self.n_extra
                self.n_extra += 1
                join.append(aux)
                ops += [((fact(lit),), (aux,), 0.0, "axiom", -1) for lit in conjunct]
            ops.append((tuple(join), (not_fact[d],), 0.0, "axiom", -1))
        self.step, self.group, self.unconditional_of, self.conditional_of = [], [], [], []
        index: dict[tuple, int] = {}
        for pre, add, cost, tag, o in ops:
            key = (tuple(sorted(set(pre))), tuple(sorted(set(add))), tag)
            r = index.get(key)
            if r is None:
                r = index[key] = len(self.pre)
                self.pre.append(key[0])
                self.add.append(key[1])
                self.cost.append(cost)
                self.members.append([])
                self.step.append(0 if tag == "axiom" else 1)
                self.group.append(-1 if tag == "axiom" else o)  # merged plain ones: the first
                self.unconditional_of.append(o if tag is not None and tag[0] == "op" else -1)
                self.conditional_of.append(o if tag is not None and tag[0] == "effect" else -1)
            if o >= 0 and o not in self.members[r]:
                self.members[r].append(o)
            self.cost[r] = min(self.cost[r], cost)
        goal_facts = _bits(task.goal_pos) + [not_fact[a] for a in _bits(task.goal_neg & negated_mask)]
        return negated, not_fact, goal_facts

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
        else:
            h = self._ff_python(state)
        return h if self.strips else self._adl_result(state, h)

    def _adl_result(self, state: int, h: float) -> float:
        """For an ADL task: helpful actions without repeats, applicable ones only (the
        relaxation drops some negated derived conditions), and 1 for 0 outside the goal."""
        task = self.task
        if self.preferred:
            applicable = task.applicable
            self.preferred = [o for o in sorted(set(self.preferred)) if applicable(o, state)]
        if h == 0 and not task.is_goal(state):
            return 1
        return h

    @cached_property
    def _python_tables(self) -> tuple[list, list, list[int]]:
        """The pure-Python hFF's tables (the C extension has its own): per fact, (operator,
        adds) of the operators it alone enables, and the other operators requiring it; per
        operator, -_PRE_WEIGHT per precondition: each reached one adds _PRE_WEIGHT plus its
        cost, so the value turns non-negative, equal to hadd's sum, with the last one.

        Axioms (step 0) are always among the "other" operators, one below that start: they
        fire when the value reaches -1, and the step of 1 every operator gets then brings
        them to the sum itself."""
        pre, add, step = self.pre, self.add, self.step
        if step is None:
            single = [tuple((o, add[o]) for o in ops if len(pre[o]) == 1) for ops in self.required_by]
            multi = [tuple(o for o in ops if len(pre[o]) > 1) for ops in self.required_by]
            return single, multi, [-_PRE_WEIGHT * len(p) for p in pre]
        single = [tuple((o, add[o]) for o in ops if len(pre[o]) == 1 and step[o]) for ops in self.required_by]
        multi = [tuple(o for o in ops if len(pre[o]) > 1 or not step[o]) for ops in self.required_by]
        return single, multi, [-_PRE_WEIGHT * len(p) - (not c) for p, c in zip(pre, step)]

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
        for o, c in zip(self._free_ops, self._free_step):
            for b in add_atoms[o]:
                if dist[b] > c:
                    dist[b] = c
                    supporter[b] = o
                    while len(buckets) <= c:
                        buckets.append([])
                    buckets[c].append(b)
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
                    if total >= _FIRES:  # the last precondition: total is the sum of their costs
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
        """Mark the relaxed plan backwards from the goals; count it (for ADL, its real
        operators), collect helpful actions and list its operators by level."""
        self._stamp += 1
        stamp, op_mark, atom_mark = self._stamp, self._op_mark, self._atom_mark
        supporter, pre_atoms, group, group_mark = self._supporter, self.pre, self.group, self._group_mark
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
            levels.append((min(dist[f], _MAX_LEVEL), len(levels), o))
            if group is None:
                h += 1
            else:
                g = group[o]
                if g >= 0 and group_mark[g] != stamp:
                    group_mark[g] = stamp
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
        """The (admissible) hmax heuristic with action costs, by Dijkstra over atoms.

        On an ADL task axioms cost 0 and each conditional effect its operator's cost: still
        admissible, as a fact's value is at most the cost of a real plan prefix reaching it
        (a maximum over chains never charges one application twice, unlike a sum)."""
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

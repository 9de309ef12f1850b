"""The compiled task: atoms as bit positions, operators as Python-int bitmasks.

A STRIPS task is operators and a goal.  ADL adds two things, kept apart so that STRIPS
search pays nothing for them: per operator, conditional effects (each a condition on the
state before the step and the atoms it adds and deletes), and derived atoms, bits of the
state recomputed from the other bits after every step by layered axioms (stratum by
stratum; a layer whose rules feed each other is iterated to its fixpoint).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field
from functools import cached_property

from ..model import Atom, Plan, State, Step

#: A ground conditional effect: (condition atoms, negated condition atoms, add, delete) as masks.
CondEffect = tuple[int, int, int, int]
#: A ground axiom: (body atoms, negated body atoms, head bit) as masks.
GroundAxiom = tuple[int, int, int]


@dataclass(frozen=True)
class AxiomLayer:
    """The ground rules of one stratum, in an order where one pass suffices unless ``recursive``."""

    rules: tuple[GroundAxiom, ...]
    recursive: bool

    def evaluate(self, state: int) -> int:
        """``state`` with this layer's heads made true where a rule body holds (the heads must
        be false in ``state``; the layers below must be evaluated)."""
        if self.recursive:
            return self._fixpoint(state)
        for body, body_neg, head in self.rules:  # in dependency order: one pass suffices
            if state & body == body and not state & body_neg:
                state |= head
        return state

    @cached_property
    def _counters(self) -> tuple[list[tuple[int, int, int, int]], dict[int, list[int]], dict[int, list[int]],
                                 list[int], int]:
        """For the counting fixpoint: per rule its body atoms from below this layer (a mask),
        its negated body, how many of its body atoms are this layer's heads, and its head's
        index; per head index the rules whose body holds it; per atom index the rules it
        triggers (each rule is listed under one of its atoms from below); the rules with no
        such atom; and the triggering atoms as a mask."""
        heads_mask = self._index[4]
        rules, watch, triggers, always = [], {}, {}, []
        trigger_mask = 0
        for r, (body, body_neg, head) in enumerate(self.rules):
            inner = body & heads_mask
            count = 0
            while inner:
                low = inner & -inner
                watch.setdefault(low.bit_length() - 1, []).append(r)
                count += 1
                inner ^= low
            fixed = body & ~heads_mask
            rules.append((fixed, body_neg, count, head.bit_length() - 1))
            if fixed:
                low = fixed & -fixed
                triggers.setdefault(low.bit_length() - 1, []).append(r)
                trigger_mask |= low
            else:
                always.append(r)
        return rules, watch, triggers, always, trigger_mask

    def _fixpoint(self, state: int) -> int:
        """The least fixpoint of a recursive layer by counting, as in semi-naive evaluation:
        a rule fires when the last of its body atoms of this layer turns true.  Only the rules
        one of whose atoms from below holds are looked at."""
        rules, watch, triggers, always, trigger_mask = self._counters
        candidates = list(always)
        m = state & trigger_mask
        while m:
            low = m & -m
            candidates += triggers[low.bit_length() - 1]
            m ^= low
        missing: dict[int, int] = {}
        queue: list[int] = []
        for r in candidates:
            fixed, body_neg, count, head = rules[r]
            if state & fixed == fixed and not state & body_neg:
                missing[r] = count
                if not count and not state >> head & 1:
                    state |= 1 << head
                    queue.append(head)
        while queue:
            for r in watch.get(queue.pop(), ()):
                left = missing.get(r, 0)
                if left > 0:
                    missing[r] = left - 1
                    if left == 1:
                        head = rules[r][3]
                        if not state >> head & 1:
                            state |= 1 << head
                            queue.append(head)
        return state

    @cached_property
    def _index(self) -> tuple[list[int], list[list[tuple[int, int]]], dict[int, list[int]], int, int]:
        """Heads in rule order, the (body, negated body) pairs of each head, per atom index
        the heads whose rules mention it, the atoms mentioned, and the heads, as a mask."""
        heads: list[int] = []
        rank: dict[int, int] = {}
        bodies: list[list[tuple[int, int]]] = []
        watch: dict[int, list[int]] = {}
        mentioned = heads_mask = 0
        for body, body_neg, head in self.rules:
            if head not in rank:
                rank[head] = len(heads)
                heads.append(head)
                bodies.append([])
                heads_mask |= head
            k = rank[head]
            bodies[k].append((body, body_neg))
            m = body | body_neg
            mentioned |= m
            while m:
                low = m & -m
                bucket = watch.setdefault(low.bit_length() - 1, [])
                if not bucket or bucket[-1] != k:
                    bucket.append(k)
                m ^= low
        return heads, bodies, watch, mentioned, heads_mask

    def update(self, state: int, changed: int) -> tuple[int, int]:
        """Bring this layer's heads up to date after the atoms in ``changed`` changed (below
        this layer or basic), re-evaluating only the heads whose rules mention a changed atom.
        Returns the state and ``changed`` with this layer's changed heads added."""
        heads, bodies, watch, mentioned, heads_mask = self._index
        touched = changed & mentioned
        if not touched:
            return state, changed
        if self.recursive:  # a fixpoint from scratch for this layer
            after = self.evaluate(state & ~heads_mask)
            return after, changed | ((after ^ state) & heads_mask)
        pending: set[int] = set()
        while touched:
            low = touched & -touched
            pending.update(watch.get(low.bit_length() - 1, ()))
            touched ^= low
        queue = sorted(pending)
        while queue:
            k = heapq.heappop(queue)
            head = heads[k]
            now = False
            for body, body_neg in bodies[k]:
                if state & body == body and not state & body_neg:
                    now = True
                    break
            if now != bool(state & head):
                state ^= head
                changed |= head
                for j in watch.get(head.bit_length() - 1, ()):  # later heads of this layer that use it
                    if j not in pending:
                        pending.add(j)
                        heapq.heappush(queue, j)
        return state, changed


@dataclass(frozen=True, eq=False)
class CompiledTask:
    """A grounded task over integer bitsets.

    Bit ``i`` of a state stands for ``atoms[i]``; static atoms (of predicates no action
    changes) are folded away and kept in ``static_atoms``.  Operator ``o`` is applicable in
    ``s`` when ``s & pre[o] == pre[o]`` and ``s & neg[o] == 0``; its successor is
    ``(s & ~delete[o]) | add[o]`` (delete-then-add, as PDDL orders effects).

    With ADL, ``conditional[o]`` lists the operator's conditional effects (evaluated in the
    state before the step; what they add wins over what anything deletes) and the bits in
    ``derived_mask`` are recomputed by ``axiom_layers`` after each step: use :meth:`apply`,
    or the inline STRIPS formula only where :attr:`is_strips` holds.
    """

    atoms: tuple[Atom, ...]
    static_atoms: frozenset[Atom]
    init: int
    goal_pos: int
    goal_neg: int
    #: False when grounding already proved the goal unreachable (no plan exists).
    goal_reachable: bool
    pre: tuple[int, ...]
    neg: tuple[int, ...]
    add: tuple[int, ...]
    delete: tuple[int, ...]
    cost: tuple[float, ...]
    steps: tuple[Step, ...]
    #: per operator, its positive precondition / add atoms as bit indices (relaxed exploration).
    pre_atoms: tuple[tuple[int, ...], ...]
    add_atoms: tuple[tuple[int, ...], ...]
    #: per atom, the operators that require it.
    required_by: tuple[tuple[int, ...], ...]
    unit_cost: bool
    stats: dict = field(default_factory=dict)
    #: per operator, its ground conditional effects (an empty tuple when no operator has any).
    conditional: tuple[tuple[CondEffect, ...], ...] = ()
    axiom_layers: tuple[AxiomLayer, ...] = ()
    #: the bits of derived atoms (recomputed, never set by an operator).
    derived_mask: int = 0
    _atom_index: dict = field(default_factory=dict, repr=False)
    _step_index: dict = field(default_factory=dict, repr=False)

    @property
    def n_operators(self) -> int:
        return len(self.steps)

    def is_goal(self, state: int) -> bool:
        return state & self.goal_pos == self.goal_pos and not state & self.goal_neg

    def applicable(self, op: int, state: int) -> bool:
        return state & self.pre[op] == self.pre[op] and not state & self.neg[op]

    @property
    def is_strips(self) -> bool:
        """True when no operator has conditional effects and no atom is derived."""
        return not self.conditional and not self.axiom_layers

    def apply(self, op: int, state: int) -> int:
        """The successor of ``state`` under operator ``op`` (which must be applicable)."""
        if self.conditional:
            add, delete = self.add[op], self.delete[op]
            for cond, cond_neg, eff_add, eff_del in self.conditional[op]:
                if state & cond == cond and not state & cond_neg:
                    add |= eff_add
                    delete |= eff_del
            after = (state & ~delete) | add
        else:
            after = (state & ~self.delete[op]) | self.add[op]
        if not self.axiom_layers:
            return after
        # ``state`` is consistent (its derived atoms follow from it): re-evaluate only the
        # derived atoms whose rules mention an atom the step changed, layer by layer
        changed = (state ^ after) & ~self.derived_mask
        for layer in self.axiom_layers:
            after, changed = layer.update(after, changed)
        return after

    def derive(self, state: int) -> int:
        """``state`` with its derived atoms recomputed from the others (from scratch)."""
        state &= ~self.derived_mask
        for layer in self.axiom_layers:
            state = layer.evaluate(state)
        return state

    def fired(self, op: int, state: int) -> tuple[int, int]:
        """The (add, delete) masks operator ``op`` applies in ``state``, conditional effects included."""
        add, delete = self.add[op], self.delete[op]
        for cond, cond_neg, eff_add, eff_del in self.conditional[op] if self.conditional else ():
            if state & cond == cond and not state & cond_neg:
                add |= eff_add
                delete |= eff_del
        return add, delete & ~add

    @cached_property
    def relaxed(self) -> CompiledTask:
        """The delete relaxation's view as a STRIPS task over the same atoms, for heuristics.

        Operator ``o < n_operators`` is operator ``o``'s unconditional part; then one operator
        per conditional effect (its operator's preconditions plus the effect's condition, at
        the operator's cost) and one per ground axiom (its body, cost 0).  ``relaxed_origin[r]``
        is the real operator of relaxed operator ``r`` (``-1`` for axioms).  Negated derived
        atoms are dropped from the conditions (a relaxation).  A STRIPS task is its own view.
        """
        if self.is_strips:
            return self
        keep = ~self.derived_mask
        pre, neg, add, delete = list(self.pre), [m & keep for m in self.neg], list(self.add), list(self.delete)
        pre_atoms, add_atoms, cost, steps = list(self.pre_atoms), list(self.add_atoms), list(self.cost), list(self.steps)
        origin = list(range(self.n_operators))
        for op, effects in enumerate(self.conditional):
            for cond, cond_neg, eff_add, eff_del in effects:
                need = self.pre[op] | cond
                pre.append(need)
                neg.append((self.neg[op] | cond_neg) & keep)
                add.append(eff_add)
                delete.append(eff_del & ~eff_add)
                pre_atoms.append(_bits(need))
                add_atoms.append(_bits(eff_add))
                cost.append(self.cost[op])
                steps.append(self.steps[op])
                origin.append(op)
        for layer in self.axiom_layers:
            for body, body_neg, head in layer.rules:
                pre.append(body)
                neg.append(body_neg & keep)
                add.append(head)
                delete.append(0)
                pre_atoms.append(_bits(body))
                add_atoms.append(_bits(head))
                cost.append(0.0)
                steps.append(Step("@axiom"))
                origin.append(-1)
        required_by: list[list[int]] = [[] for _ in self.atoms]
        for o, atoms in enumerate(pre_atoms):
            for i in atoms:
                required_by[i].append(o)
        view = CompiledTask(
            atoms=self.atoms, static_atoms=self.static_atoms, init=self.init, goal_pos=self.goal_pos,
            goal_neg=self.goal_neg & keep, goal_reachable=self.goal_reachable, pre=tuple(pre), neg=tuple(neg),
            add=tuple(add), delete=tuple(delete), cost=tuple(cost), steps=tuple(steps), pre_atoms=tuple(pre_atoms),
            add_atoms=tuple(add_atoms), required_by=tuple(map(tuple, required_by)), unit_cost=self.unit_cost,
            stats=self.stats, _atom_index=self._atom_index, _step_index=self._step_index)
        object.__setattr__(view, "relaxed_origin", tuple(origin))
        return view

    @cached_property
    def relaxed_origin(self) -> tuple[int, ...]:
        """For a relaxed view, the real operator of each of its operators (``-1``: an axiom)."""
        return tuple(range(self.n_operators))

    def atom_index(self, atom: Atom) -> int | None:
        """The bit of a fluent ``atom``; None for static or unreachable atoms."""
        return self._atom_index.get(atom)

    def operator(self, step: Step) -> int | None:
        """The operator of a ground action; None when it is not reachable."""
        return self._step_index.get(step)

    def fluents(self, state: int) -> frozenset[Atom]:
        """The fluent atoms true in ``state``."""
        out, atoms = [], self.atoms
        while state:
            low = state & -state
            out.append(atoms[low.bit_length() - 1])
            state ^= low
        return frozenset(out)

    def to_state(self, state: int) -> State:
        """The full state as atoms: the true fluents plus the static atoms (derived atoms are
        left out: they follow from the others)."""
        return self.fluents(state & ~self.derived_mask) | self.static_atoms

    def derived_atoms(self, state: int) -> frozenset[Atom]:
        """The derived atoms true in ``state``, the domain's and the grounder's own."""
        return self.fluents(state & self.derived_mask)

    def from_atoms(self, atoms) -> int:
        """The bitset of the fluent atoms in ``atoms`` (static and unknown atoms are ignored),
        with its derived atoms computed."""
        bits = 0
        for atom in atoms:
            i = self._atom_index.get(atom)
            if i is not None:
                bits |= 1 << i
        return self.derive(bits) if self.axiom_layers else bits

    def simulate(self, plan: Plan) -> tuple[list[int], float] | None:
        """The states a plan visits and its cost, or None when a step is not applicable."""
        state, states, cost = self.init, [self.init], 0.0
        for step in plan:
            op = self._step_index.get(step)
            if op is None or not self.applicable(op, state):
                return None
            state = self.apply(op, state)
            cost += self.cost[op]
            states.append(state)
        return states, cost


def _bits(mask: int) -> tuple[int, ...]:
    out = []
    while mask:
        low = mask & -mask
        out.append(low.bit_length() - 1)
        mask ^= low
    return tuple(out)

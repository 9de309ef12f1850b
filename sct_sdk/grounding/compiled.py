"""The compiled task: atoms as bit positions, operators as Python-int bitmasks.

A STRIPS task is operators and a goal.  ADL adds two things, kept apart so that STRIPS
search pays nothing for them: per operator, conditional effects (each a condition on the
state before the step and the atoms it adds and deletes), and derived atoms, bits of the
state recomputed from the other bits after every step by layered axioms (one layer per
recursive component of the derived predicates, iterated to its fixpoint and kept up by
delete-and-rederive, and one per run of non-recursive ones, evaluated in one pass).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

from ..model import Atom, Plan, State, Step

#: A ground conditional effect: (condition atoms, negated condition atoms, add, delete) as masks.
CondEffect = tuple[int, int, int, int]
#: A ground axiom: (body atoms, negated body atoms, head bit) as masks.
GroundAxiom = tuple[int, int, int]


class _Recursion(NamedTuple):
    """The indexes of a recursive layer's rules (each rule as ``(body, negated body, head index)``)."""

    rules: list[tuple[int, int, int]]
    #: per atom index, the rules whose body holds it; the rules whose negated body holds it
    uses: dict[int, list[int]]
    uses_negated: dict[int, list[int]]
    #: per head index, its rules
    rules_of: dict[int, list[int]]
    #: the rules without a head of the layer in their body, by the first of their body atoms
    #: (a mask of those atoms), and those with an empty body
    seeds: dict[int, list[int]]
    seed_mask: int
    always: list[int]


@dataclass(frozen=True)
class AxiomLayer:
    """Ground rules evaluated together: those of a run of non-recursive derived predicates, in
    an order where one pass suffices, or those of one recursive component (``recursive``),
    iterated to their fixpoint."""

    rules: tuple[GroundAxiom, ...]
    recursive: bool

    def evaluate(self, state: int) -> int:
        """``state`` with this layer's heads made true where a rule body holds (the heads must
        be false in ``state``; the layers below must be evaluated)."""
        if self.recursive:
            g = self._recursion
            candidates = list(g.always)
            for i in _bits(state & g.seed_mask):
                candidates += g.seeds[i]
            return self._close(state, candidates)
        for body, body_neg, head in self.rules:  # in dependency order: one pass suffices
            if state & body == body and not state & body_neg:
                state |= head
        return state

    @cached_property
    def _masks(self) -> tuple[int, int]:
        """The atoms the rules mention and their heads, as masks."""
        mentioned = heads = 0
        for body, body_neg, head in self.rules:
            mentioned |= body | body_neg
            heads |= head
        return mentioned, heads

    @cached_property
    def _recursion(self) -> _Recursion:
        """The indexes of a recursive layer."""
        heads_mask = self._masks[1]
        rules, uses, uses_negated, rules_of, seeds, always = [], {}, {}, {}, {}, []
        seed_mask = 0
        for r, (body, body_neg, head) in enumerate(self.rules):
            h = head.bit_length() - 1
            rules.append((body, body_neg, h))
            rules_of.setdefault(h, []).append(r)
            for i in _bits(body):
                uses.setdefault(i, []).append(r)
            for i in _bits(body_neg):
                uses_negated.setdefault(i, []).append(r)
            if not body & heads_mask:
                if body:
                    low = body & -body
                    seeds.setdefault(low.bit_length() - 1, []).append(r)
                    seed_mask |= low
                else:
                    always.append(r)
        return _Recursion(rules, uses, uses_negated, rules_of, seeds, seed_mask, always)

    def _close(self, state: int, candidates: Iterable[int]) -> int:
        """The least fixpoint of this layer above ``state``, where only the ``candidates``
        rules may have a body that holds and a head that does not: fire those, then the rules
        using each new head (semi-naive evaluation)."""
        g = self._recursion
        rules, uses = g.rules, g.uses
        queue: list[int] = []
        while True:
            for r in candidates:
                body, body_neg, head = rules[r]
                if state & body == body and not state & body_neg and not state >> head & 1:
                    state |= 1 << head
                    queue.append(head)
            if not queue:
                return state
            candidates = uses.get(queue.pop(), ())

    def _update_recursive(self, state: int, changed: int) -> int:
        """This recursive layer's heads brought up to date incrementally: when an atom its
        rules use turned false (or one they negate turned true), the heads derived through it
        are deleted, then rederived where another rule holds (DRed); then the rules that an
        atom's change may have made hold fire, to the fixpoint."""
        g = self._recursion
        rules, uses, uses_negated = g.rules, g.uses, g.uses_negated
        good: list[int] = []
        bad: list[int] = []
        m = changed
        while m:
            low = m & -m
            m ^= low
            i = low.bit_length() - 1
            if state & low:  # gained
                good += uses.get(i, ())
                bad += uses_negated.get(i, ())
            else:
                bad += uses.get(i, ())
                good += uses_negated.get(i, ())
        if bad:
            old = state ^ changed  # the state before the step (this layer's heads are still as then)
            doomed = 0
            while bad:  # a head is doomed when a rule that held before the step uses a lost or doomed atom
                body, body_neg, head = rules[bad.pop()]
                if old >> head & 1 and not doomed >> head & 1 and old & body == body and not old & body_neg:
                    doomed |= 1 << head
                    bad += uses.get(head, ())
            state &= ~doomed
            for h in _bits(doomed):
                good += g.rules_of[h]
        return self._close(state, good)

    @cached_property
    def _index(self) -> tuple[list[int], list[list[tuple[int, int]]], dict[int, int], list[int]]:
        """For a non-recursive layer: its heads in rule order (a head's rank is its place), the
        (body, negated body) pairs of each head, per atom index the ranks of the heads whose
        rules mention it (a mask), and the same per head."""
        heads: list[int] = []
        rank: dict[int, int] = {}
        bodies: list[list[tuple[int, int]]] = []
        watch: dict[int, int] = {}
        for body, body_neg, head in self.rules:
            if head not in rank:
                rank[head] = len(heads)
                heads.append(head)
                bodies.append([])
            k = rank[head]
            bodies[k].append((body, body_neg))
            for i in _bits(body | body_neg):
                watch[i] = watch.get(i, 0) | 1 << k
        return heads, bodies, watch, [watch.get(head.bit_length() - 1, 0) for head in heads]

    def update(self, state: int, changed: int) -> tuple[int, int]:
        """Bring this layer's heads up to date after the atoms in ``changed`` changed (below
        this layer or basic), re-evaluating only the heads whose rules mention a changed atom.
        Returns the state and ``changed`` with this layer's changed heads added."""
        mentioned, heads_mask = self._masks
        touched = changed & mentioned
        if not touched:
            return state, changed
        if self.recursive:
            after = self._update_recursive(state, touched)
            return after, changed | ((after ^ state) & heads_mask)
        heads, bodies, watch, users = self._index
        pending = 0  # the ranks of the heads to re-evaluate, in rank order (the heads used come first)
        while touched:
            low = touched & -touched
            pending |= watch[low.bit_length() - 1]
            touched ^= low
        while pending:
            low = pending & -pending
            pending ^= low
            k = low.bit_length() - 1
            head = heads[k]
            for body, body_neg in bodies[k]:
                if state & body == body and not state & body_neg:
                    now = True
                    break
            else:
                now = False
            if now != bool(state & head):
                state ^= head
                changed |= head
                pending |= users[k]  # later heads of this layer that use it
        return state, changed


@dataclass(frozen=True, eq=False)
class CompiledTask:
    """A grounded task over integer bitsets.

    Bit ``i`` of a state stands for ``atoms[i]``; static atoms (of predicates no action
    changes, and of derived predicates over those only) are folded away and kept in
    ``static_atoms``.  Operator ``o`` is applicable in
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
    #: the true derived atoms of the static derived predicates (those over static predicates
    #: only): evaluated once by the grounder, no bits, also in ``static_atoms``
    static_derived: frozenset[Atom] = frozenset()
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
            stats=self.stats, static_derived=self.static_derived, _atom_index=self._atom_index,
            _step_index=self._step_index)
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
        return self.fluents(state & ~self.derived_mask) | self._static_basic

    @cached_property
    def _static_basic(self) -> frozenset[Atom]:
        return self.static_atoms - self.static_derived

    def derived_atoms(self, state: int) -> frozenset[Atom]:
        """The derived atoms true in ``state``, the domain's and the grounder's own (the static
        ones included)."""
        return self.fluents(state & self.derived_mask) | self.static_derived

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

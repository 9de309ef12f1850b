"""The compiled task: atoms as bit positions, operators as Python-int bitmasks."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model import Atom, Plan, State, Step


@dataclass(frozen=True, eq=False)
class CompiledTask:
    """A grounded task over integer bitsets.

    Bit ``i`` of a state stands for ``atoms[i]``; static atoms (of predicates no action
    changes) are folded away and kept in ``static_atoms``.  Operator ``o`` is applicable in
    ``s`` when ``s & pre[o] == pre[o]`` and ``s & neg[o] == 0``; its successor is
    ``(s & ~delete[o]) | add[o]`` (delete-then-add, as PDDL orders effects).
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
    _atom_index: dict = field(default_factory=dict, repr=False)
    _step_index: dict = field(default_factory=dict, repr=False)

    @property
    def n_operators(self) -> int:
        return len(self.steps)

    def is_goal(self, state: int) -> bool:
        return state & self.goal_pos == self.goal_pos and not state & self.goal_neg

    def applicable(self, op: int, state: int) -> bool:
        return state & self.pre[op] == self.pre[op] and not state & self.neg[op]

    def apply(self, op: int, state: int) -> int:
        return (state & ~self.delete[op]) | self.add[op]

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
        """The full state as atoms: the true fluents plus the static atoms."""
        return self.fluents(state) | self.static_atoms

    def from_atoms(self, atoms) -> int:
        """The bitset of the fluent atoms in ``atoms`` (static and unknown atoms are ignored)."""
        bits = 0
        for atom in atoms:
            i = self._atom_index.get(atom)
            if i is not None:
                bits |= 1 << i
        return bits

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

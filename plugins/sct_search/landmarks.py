"""Fact landmarks and the landmark-count heuristic (LAMA's hLM, simplified).

Landmarks are found by backchaining from the goals (Zhu & Givan / RHW style): for a landmark
``p`` not true initially, its *first achievers* are the operators adding ``p`` that are
relaxed-reachable without ever reaching ``p``; preconditions shared by all first achievers
are landmarks too, ordered greedy-necessarily before ``p``.  Facts live in the relaxed fact
space of :class:`RelaxedExploration` (atoms, then "not" facts of negated atoms).

A state's accepted landmarks are inherited from its parent plus those true in it;
``hLM = |not accepted| + |accepted but needed again|`` (false goals, and false greedy-necessary
parents of landmarks not yet accepted).

On an ADL task the facts are those of the relaxed view (axioms, negated axioms and
conditional effects are achievers like operators; auxiliary facts of negated axioms are
backchained through but are no landmarks themselves), and landmarks of derived atoms are
accepted like any other, from the state's bits.  A preferred operator achieves an open
landmark by the effects it has in the state (:meth:`CompiledTask.fired`: conditional
effects whose condition holds); derived landmarks are not checked there (that would need
the successor's axioms).
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import itemgetter

from sct_sdk.grounding import CompiledTask

from .heuristics import RelaxedExploration

#: landmarks beyond this many are not backchained from (bounds the set-up on huge tasks)
MAX_LANDMARKS = 400


def _first_achievers(relaxed: RelaxedExploration, init_facts: list[int], fact: int,
                     achievers: list[int]) -> list[int]:
    """The ``achievers`` of ``fact`` that are relaxed-reachable without reaching ``fact``.

    The exploration never fires an operator adding ``fact`` and stops as soon as every
    achiever has all its preconditions.
    """
    if relaxed.native is not None:
        return relaxed.native.first_achievers(init_facts, fact, achievers)
    reached = [False] * len(relaxed.required_by)
    unsat = [len(p) for p in relaxed.pre]
    waiting = sum(1 for o in achievers if unsat[o])
    queue = [f for f in init_facts if f != fact]
    for f in queue:
        reached[f] = True
    fire = [o for o, p in enumerate(relaxed.pre) if not p]
    while (queue or fire) and waiting:
        for o in fire:
            adds = relaxed.add[o]
            if fact in adds:
                waiting -= 1
                continue
            for b in adds:
                if not reached[b]:
                    reached[b] = True
                    queue.append(b)
        fire = []
        nxt, queue = queue, []
        for f in nxt:
            for o in relaxed.required_by[f]:
                unsat[o] -= 1
                if not unsat[o]:
                    fire.append(o)
    return [o for o in achievers if not unsat[o]]


@dataclass(frozen=True)
class Landmarks:
    """Landmark facts as two atom masks (true-atom landmarks, false-atom landmarks)."""

    atoms: int  # atoms that must be true at some point
    negated: int  # atoms that must be false at some point
    goal_atoms: int
    goal_negated: int
    #: per landmark atom bit index / negated atom bit index: (parent atoms mask, parent negated mask)
    parents_of_atom: dict[int, tuple[int, int]]
    parents_of_negated: dict[int, tuple[int, int]]

    @property
    def count(self) -> int:
        return self.atoms.bit_count() + self.negated.bit_count()


def find_landmarks(task: CompiledTask, relaxed: RelaxedExploration) -> Landmarks:
    """Backchain landmarks from the goals (see the module docstring)."""
    n = len(task.atoms)
    negated_atom = {k: bit.bit_length() - 1 for bit, k in relaxed.negated}
    init_facts = relaxed.facts(task.init)
    init_set = set(init_facts)
    goals = relaxed.goal_facts
    found: dict[int, set[int]] = {g: set() for g in goals}
    queue = list(goals)
    adders: list[list[int]] = [[] for _ in relaxed.required_by]
    for o, adds in enumerate(relaxed.add):
        for f in adds:
            adders[f].append(o)
    while queue and len(found) < MAX_LANDMARKS:
        p = queue.pop(0)
        if p in init_set:
            continue
        achievers = _first_achievers(relaxed, init_facts, p, adders[p])
        if not achievers:
            continue
        shared = set(relaxed.pre[achievers[0]]).intersection(*(relaxed.pre[o] for o in achievers[1:]))
        for q in sorted(shared):
            found[p].add(q)
            if q not in found:
                found[q] = set()
                queue.append(q)

    def split(facts) -> tuple[int, int]:
        atoms = negs = 0
        for f in facts:
            if f < n:
                atoms |= 1 << f
            elif f in negated_atom:
                negs |= 1 << negated_atom[f]
        return atoms, negs

    atoms, negs = split(found)
    return Landmarks(atoms, negs, task.goal_pos, task.goal_neg,
                     {f: split(ps) for f, ps in found.items() if f < n},
                     {negated_atom[f]: split(ps) for f, ps in found.items() if f in negated_atom})


class _ParentUnion:
    """The union of the parent masks of a set of landmarks, taken a byte of the set at a time.

    Only the byte positions that hold a landmark are read; each maps a byte value to its
    landmarks' union, filled on first use.
    """

    def __init__(self, parents: dict[int, tuple[int, int]], width: int):
        self.parents = parents
        self.n_bytes = max(1, (width + 7) // 8)
        self.positions = sorted({i // 8 for i in parents})
        self._pick = itemgetter(*self.positions, 0) if self.positions else None  # 0: always a tuple
        self.rows: list[dict[int, tuple[int, int]]] = [{} for _ in range(self.n_bytes)]

    def __call__(self, landmarks: int) -> tuple[int, int]:
        atoms = negs = 0
        if not landmarks:
            return atoms, negs
        rows = self.rows
        for j, b in zip(self.positions, self._pick(landmarks.to_bytes(self.n_bytes, "little"))):
            if b:
                union = rows[j].get(b)
                if union is None:
                    union = rows[j][b] = self._union(8 * j, b)
                atoms |= union[0]
                negs |= union[1]
        return atoms, negs

    def _union(self, first_bit: int, byte: int) -> tuple[int, int]:
        atoms = negs = 0
        for i in range(8):
            if byte >> i & 1:
                pa, pn = self.parents[first_bit + i]
                atoms |= pa
                negs |= pn
        return atoms, negs


class LandmarkCount:
    """hLM over accepted-landmark pairs ``(atoms, negated)`` carried along search paths."""

    def __init__(self, landmarks: Landmarks):
        self.lm = landmarks
        self._atom_parents = _ParentUnion(landmarks.parents_of_atom, landmarks.atoms.bit_length())
        self._negated_parents = _ParentUnion(landmarks.parents_of_negated, landmarks.negated.bit_length())

    def accept(self, parent: tuple[int, int] | None, state: int) -> tuple[int, int]:
        """The landmarks accepted in ``state``: the parent's plus those true now."""
        lm = self.lm
        atoms, negs = parent if parent is not None else (0, 0)
        return atoms | (state & lm.atoms), negs | (~state & lm.negated)

    def value(self, accepted: tuple[int, int], state: int) -> int:
        lm = self.lm
        acc_atoms, acc_negs = accepted
        open_atoms, open_negs = lm.atoms & ~acc_atoms, lm.negated & ~acc_negs
        # needed again: false goals and false parents of landmarks not yet accepted
        atoms_a, negs_a = self._atom_parents(open_atoms)
        atoms_n, negs_n = self._negated_parents(open_negs)
        need_atoms = (lm.goal_atoms | atoms_a | atoms_n) & ~state
        need_negs = (lm.goal_negated | negs_a | negs_n) & state
        again = (need_atoms & acc_atoms).bit_count() + (need_negs & acc_negs).bit_count()
        return open_atoms.bit_count() + open_negs.bit_count() + again

    def preferred(self, accepted: tuple[int, int], task: CompiledTask, ops: list[int],
                  state: int | None = None) -> list[int]:
        """Applicable operators that achieve a landmark not yet accepted (on an ADL task, by
        their effects in ``state``, conditional ones included)."""
        open_atoms = self.lm.atoms & ~accepted[0]
        open_negs = self.lm.negated & ~accepted[1]
        if task.is_strips or state is None:
            add, delete = task.add, task.delete
            return [o for o in ops if add[o] & open_atoms or delete[o] & open_negs]
        out = []
        for o in ops:
            add, delete = task.fired(o, state)
            if add & open_atoms or delete & open_negs:
                out.append(o)
        return out

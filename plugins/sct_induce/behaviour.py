"""Whether two domains behave alike on a problem: same successors in every reachable state.

The reference task is explored breadth-first from its initial state, the candidate in
lockstep.  In each reached state the set of successor states other than the state itself
(as atoms, restricted to the candidate's predicates) must be the same under both; a
difference is reported with the state and a successor only one of them has.  Exploration
stops after ``max_states`` reference states; the comparison is then partial (``complete``
is false).

States are compared as atoms: the fluents, static facts and, in an ADL domain, the atoms of
the domain's derived predicates (so a candidate that derives ``clear`` behaves like a
reference that keeps it as a fluent); successors are the grounded task's ``apply``
(conditional effects, derived atoms recomputed).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from sct_sdk.grounding import SuccessorGenerator, compile_task
from sct_sdk.model import Atom, Task


@dataclass(frozen=True)
class Comparison:
    same: bool
    complete: bool  # the whole reachable state space was compared
    states: int  # reference states compared
    difference: str = ""


class _Explorer:
    """Successor states of one task as atom sets, keyed by the task's bitsets."""

    def __init__(self, task: Task, keep: frozenset[str] | None = None):
        self.compiled = compile_task(task)
        self.successors = SuccessorGenerator(self.compiled)
        self.keep = keep
        #: the domain's derived predicates (ADL): their atoms are part of a state as seen here
        #: (the grounder's own derived atoms, named '@...', are not)
        self.derived = task.domain.derived

    def atoms(self, bits: int) -> frozenset[Atom]:
        state = self.compiled.to_state(bits)
        if self.derived:
            state |= {a for a in self.compiled.derived_atoms(bits) if a.predicate in self.derived}
        if self.keep is None:
            return state
        return frozenset(a for a in state if a.predicate in self.keep)

    def successors_of(self, bits: int) -> dict[frozenset[Atom], int]:
        """The successors that change the state (a step that changes nothing is no behaviour)."""
        c, here = self.compiled, self.atoms(bits)
        out = {self.atoms(n): n for n in (c.apply(o, bits) for o in self.successors.applicable(bits))}
        out.pop(here, None)
        return out


def compare_behaviour(reference: Task, candidate: Task, max_states: int = 2000) -> Comparison:
    """Compare ``candidate`` with ``reference`` on the states reachable from the initial state."""
    keep = frozenset(candidate.domain.predicates)
    ref = _Explorer(reference, keep)
    cand = _Explorer(candidate)
    start = (ref.compiled.init, cand.compiled.init)
    if ref.atoms(start[0]) != cand.atoms(start[1]):
        return Comparison(False, True, 0, "the initial states differ")
    seen = {start[0]}
    queue = deque([start])
    compared = 0
    while queue:
        if compared >= max_states:
            return Comparison(True, False, compared)
        ref_bits, cand_bits = queue.popleft()
        compared += 1
        ref_next = ref.successors_of(ref_bits)
        cand_next = cand.successors_of(cand_bits)
        if ref_next.keys() != cand_next.keys():
            return Comparison(False, True, compared, _difference(ref.atoms(ref_bits), ref_next, cand_next))
        for atoms, bits in ref_next.items():
            if bits not in seen:
                seen.add(bits)
                queue.append((bits, cand_next[atoms]))
    return Comparison(True, True, compared)


def _difference(state: frozenset[Atom], ref_next: dict, cand_next: dict) -> str:
    def changes(successor: frozenset[Atom]) -> str:
        added = " ".join(str(a) for a in sorted(successor - state))
        deleted = " ".join(f"(not {a})" for a in sorted(state - successor))
        return "[" + " ".join(x for x in (added, deleted) if x) + "]"

    gained = sorted(cand_next.keys() - ref_next.keys(), key=sorted)
    lost = sorted(ref_next.keys() - cand_next.keys(), key=sorted)
    parts = []
    if gained:
        parts.append(f"allows {changes(gained[0])}")
    if lost:
        parts.append(f"no longer allows {changes(lost[0])}")
    return " and ".join(parts) + f" in the state {' '.join(str(a) for a in sorted(state))}"

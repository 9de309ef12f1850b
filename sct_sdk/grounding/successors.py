"""A successor generator that tests each precondition atom once per state, not once per operator.

Operators are stored in a trie over their positive precondition atoms, sorted by how many
operators need each atom (most shared first, as Fast Downward's decision tree does).  A
lookup walks only the branches whose atom holds in the state: it visits the true atoms of
each node's child mask, never the operators that cannot apply.
"""

from __future__ import annotations

from functools import cached_property

from .compiled import CompiledTask


class SuccessorGenerator:
    """``applicable(state)``: the operators applicable in a state, in operator order."""

    def __init__(self, task: CompiledTask):
        self.task = task

    @cached_property
    def _tables(self) -> tuple[tuple, tuple, tuple, tuple]:
        """The trie, built on first use (a search with its own generator never needs it):
        per node, the operators ending there without / with negative preconditions, the mask
        of its children's atoms, and its children by atom bit."""
        task = self.task
        rank = {a: (-len(ops), a) for a, ops in enumerate(task.required_by)}
        trie: list[tuple[list[int], dict[int, int]]] = [([], {})]
        for op, pre in enumerate(task.pre_atoms):
            node = 0
            for atom in sorted(pre, key=rank.__getitem__):
                children = trie[node][1]
                if atom not in children:
                    children[atom] = len(trie)
                    trie.append(([], {}))
                node = children[atom]
            trie[node][0].append(op)
        neg = task.neg
        any_neg = any(neg)
        bit = [1 << a for a in range(len(task.atoms))]  # one int per atom, shared by the nodes
        leaf: dict[int, int] = {}  # shared by the nodes without children (never changed)
        plain, guarded, masks, child = [], [], [], []
        for ops, ch in trie:
            #: per node: operators ending here without / with negative preconditions
            plain.append(tuple(o for o in ops if not neg[o]) if any_neg else tuple(ops))
            guarded.append(tuple(o for o in ops if neg[o]) if any_neg else ())
            mask = 0
            for a in ch:
                mask |= bit[a]
            masks.append(mask)
            child.append({bit[a]: n for a, n in ch.items()} if ch else leaf)
        return tuple(plain), tuple(guarded), tuple(masks), tuple(child)

    def applicable(self, state: int) -> list[int]:
        """Applicable operators of ``state``, sorted by operator index."""
        out: list[int] = []
        plain, guarded, child_mask, child = self._tables
        neg = self.task.neg
        stack = [0]
        pop, push = stack.pop, stack.append
        while stack:
            node = pop()
            if plain[node]:
                out.extend(plain[node])
            for o in guarded[node]:
                if not state & neg[o]:
                    out.append(o)
            m = state & child_mask[node]
            if m:
                kids = child[node]
                while m:
                    low = m & -m
                    push(kids[low])
                    m ^= low
        out.sort()
        return out

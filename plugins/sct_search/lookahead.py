"""Relaxed-plan lookahead (YAHSP's, simplified): from an evaluated state, apply the operators
of its relaxed plan in level order for as long as any of them applies.

The relaxed plan usually holds a good stretch of a real plan; following it jumps over the
plateaus where hFF alone would make the search expand states breadth-first.  Each step
applies the first operator, in level order, that applies (the first of its members that
does) and drops it from the relaxed plan, until none applies.

On an ADL task the relaxed plan's operators are those of the relaxed view: an operator's
unconditional part or one of its conditional effects stands for the real operator (its
:attr:`RelaxedExploration.members`), applied whole with ``task.apply``.  So the plan is
followed by real operators, each once (at its first level, as hFF counts them): applying
one for each of its effects would undo what the first application did (a rotation in
rubiks-cube, whose relaxed plans hold one effect of each move many times).  Axioms have no
members and are skipped.
"""

from __future__ import annotations

from sct_sdk.grounding import CompiledTask

from .heuristics import RelaxedExploration


def relaxed_plan_lookahead(task: CompiledTask, relaxed: RelaxedExploration, state: int) -> list[tuple[int, int]]:
    """The (operator, state after it) pairs of the lookahead from ``state``, evaluated last by
    ``relaxed.ff``; empty when no relaxed-plan operator changes it."""
    pre, neg, add, delete, members = task.pre, task.neg, task.add, task.delete, relaxed.members
    strips, apply = task.is_strips, task.apply
    pending, path = list(relaxed.relaxed_plan), []
    if not strips:  # one entry per real operator (its group), axioms dropped
        group, seen, kept = relaxed.group, set(), []
        for r in pending:
            g = group[r]
            if g >= 0 and g not in seen:
                seen.add(g)
                kept.append(r)
        pending = kept
    while True:
        for k, r in enumerate(pending):
            for op in members[r]:
                need = pre[op]
                if state & need == need and not state & neg[op]:
                    break
            else:
                continue
            break
        else:
            return path
        del pending[k]
        after = (state & ~delete[op]) | add[op] if strips else apply(op, state)
        if after != state:
            state = after
            path.append((op, state))

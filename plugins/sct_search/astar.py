"""A* with an admissible heuristic (LM-cut by default): optimal plans under action costs.

Nodes are ordered by f = g + h, then by lower h, then first-in first-out.  A state whose g
improves is re-queued (a stale entry is skipped when popped); the goal test happens at
expansion, so the first goal popped is optimal as long as the heuristic is admissible (with
an inconsistent one, such as LM-cut, a closed state whose g improves is expanded again).

Successors are ``(state & ~delete) | add`` inline for STRIPS tasks and ``task.apply`` (its
conditional effects and derived atoms) otherwise.
"""

from __future__ import annotations

from heapq import heappop, heappush
from typing import Callable

from sct_sdk.grounding import CompiledTask, SuccessorGenerator

from .heuristics import INFINITY
from .limits import Limits
from .space import Outcome, SearchSpace

CHECK_EVERY = 4


def astar(task: CompiledTask, successors: SuccessorGenerator, h: Callable[[int], float], limits: Limits,
          rank: list[int] | None = None) -> Outcome:
    """Search from ``task.init`` guided by ``h`` (state -> admissible estimate); ``rank``
    (operator -> position) reorders successors for ties."""
    space = SearchSpace()
    space.add(task.init, -1, -1)
    cost, add, delete, goal_pos, goal_neg = task.cost, task.add, task.delete, task.goal_pos, task.goal_neg
    strips, apply = task.is_strips, task.apply
    ids, bits, parent, parent_op, hval = space.ids, space.bits, space.parent, space.parent_op, space.h
    g = [0.0]
    closed: set[int] = set()
    h0 = h(task.init)
    hval[0] = h0
    if h0 == INFINITY:
        space.dead_ends.append((0, "relaxed goal unreachable"))
        return Outcome(space, None, 0, 0)
    open_list = [(h0, h0, 0, 0)]
    expanded = generated = counter = 0
    while open_list:
        _, _, _, sid = heappop(open_list)
        if sid in closed:
            continue
        closed.add(sid)
        state = bits[sid]
        if state & goal_pos == goal_pos and not state & goal_neg:
            return Outcome(space, sid, expanded, generated)
        expanded += 1
        if expanded % CHECK_EVERY == 0:
            stop = limits.exceeded(len(bits) + len(open_list) // 2)
            if stop:
                return Outcome(space, None, expanded, generated, stop)
        ops = successors.applicable(state)
        if not ops:
            space.dead_ends.append((sid, "no applicable action"))
            continue
        if rank is not None:
            ops.sort(key=rank.__getitem__)
        generated += len(ops)
        base = g[sid]
        for op in ops:
            child = (state & ~delete[op]) | add[op] if strips else apply(op, state)
            new_g = base + cost[op]
            cid = ids.get(child)
            if cid is None:
                cid = space.add(child, sid, op)
                g.append(new_g)
                value = h(child)
                hval[cid] = value
                stop = limits.exceeded(len(bits) + len(open_list) // 2)  # LM-cut calls can be slow
                if stop:
                    return Outcome(space, None, expanded, generated, stop)
                if value == INFINITY:
                    space.dead_ends.append((cid, "relaxed goal unreachable"))
                    closed.add(cid)
                    continue
            elif new_g < g[cid] and hval[cid] != INFINITY:
                g[cid] = new_g
                parent[cid], parent_op[cid] = sid, op
                closed.discard(cid)
            else:
                continue
            counter += 1
            heappush(open_list, (new_g + hval[cid], hval[cid], counter, cid))
    return Outcome(space, None, expanded, generated)

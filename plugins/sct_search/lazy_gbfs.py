"""Greedy best-first search with deferred evaluation and preferred operators (LAMA's lazy GBFS).

Successors are queued with their parent's heuristic values and evaluated only when popped.
Queues alternate, as in LAMA: hFF, hLM (when landmarks are given), and the same two holding
only successors by preferred operators (hFF's helpful actions and landmark achievers).
Whenever a heuristic reaches a new best value the preferred queues get 1000 extra turns, as
Fast Downward boosts them.  Ties are first-in first-out, so the operator order decides, and
the result is deterministic.
"""

from __future__ import annotations

from heapq import heappop, heappush

from sct_sdk.grounding import CompiledTask, SuccessorGenerator

from .heuristics import INFINITY, RelaxedExploration
from .landmarks import LandmarkCount
from .limits import Limits
from .space import Outcome, SearchSpace

BOOST = 1000
CHECK_EVERY = 4


def lazy_gbfs(task: CompiledTask, successors: SuccessorGenerator, h: RelaxedExploration, limits: Limits,
              rank: list[int] | None = None, landmarks: LandmarkCount | None = None) -> Outcome:
    """Search from ``task.init``; ``rank`` (operator -> position) reorders successors for ties."""
    space = SearchSpace()
    space.add(task.init, -1, -1)
    # queue order as LAMA's: [ff, lm, preferred ff, preferred lm]; queue q has key q % n_heuristics
    n_heuristics = 2 if landmarks is not None else 1
    queues: list[list] = [[] for _ in range(2 * n_heuristics)]
    plain, boosted = queues[:n_heuristics], queues[n_heuristics:]
    priority = [0] * len(queues)
    best = [INFINITY, INFINITY]
    accepted = [landmarks.accept(None, task.init)] if landmarks is not None else None
    add, delete, goal_pos, goal_neg = task.add, task.delete, task.goal_pos, task.goal_neg
    ids, bits = space.ids, space.bits
    expanded = generated = counter = 0
    sid, state = 0, task.init
    while True:
        if state & goal_pos == goal_pos and not state & goal_neg:
            return Outcome(space, sid, expanded, generated)
        value = h.ff(state)
        space.h[sid] = value
        if value == INFINITY:
            space.dead_ends.append((sid, "relaxed goal unreachable"))
        else:
            ops = successors.applicable(state)
            if not ops:
                space.dead_ends.append((sid, "no applicable action"))
            if rank is not None:
                ops.sort(key=rank.__getitem__)
            preferred = set(h.preferred)
            keys: tuple[float, ...] = (value,)
            if landmarks is not None:
                lm_value = landmarks.value(accepted[sid], state)
                preferred.update(landmarks.preferred(accepted[sid], task, ops))
                keys = (value, lm_value)
                progress = value < best[0] or lm_value < best[1]
                best = [min(best[0], value), min(best[1], lm_value)]
            else:
                progress = value < best[0]
                best[0] = min(best[0], value)
            if progress:
                for q in range(n_heuristics, len(queues)):
                    priority[q] -= BOOST
            expanded += 1
            plain_keyed, boosted_keyed = list(zip(keys, plain)), list(zip(keys, boosted))
            for op in ops:
                counter += 1
                for key, queue in plain_keyed:
                    heappush(queue, (key, counter, sid, op))
                if op in preferred:
                    for key, queue in boosted_keyed:
                        heappush(queue, (key, counter, sid, op))
            generated += len(ops)
        # pop the next (parent, operator) whose successor is new
        while True:
            choice = -1
            for q, queue in enumerate(queues):
                if queue and (choice < 0 or priority[q] < priority[choice]):
                    choice = q
            if choice < 0:
                return Outcome(space, None, expanded, generated)
            priority[choice] += 1
            _, _, parent, op = heappop(queues[choice])
            state = (bits[parent] & ~delete[op]) | add[op]
            if state not in ids:
                break
        sid = space.add(state, parent, op)
        if accepted is not None:
            accepted.append(landmarks.accept(accepted[parent], state))
        if sid % CHECK_EVERY == 0:
            stop = limits.exceeded(len(bits) + sum(map(len, queues)) * 2 // 5)
            if stop:
                return Outcome(space, None, expanded, generated, stop)

"""Turn a finished search into a :class:`SearchTrace` faithful to what the search did."""

from __future__ import annotations

from collections.abc import Callable

from sct_sdk.grounding import CompiledTask, SuccessorGenerator
from sct_sdk.planners import DeadEnd, SearchTrace, TraceStep

from .space import SearchSpace


def build_trace(task: CompiledTask, successors: SuccessorGenerator, space: SearchSpace, ops: list[int],
                evaluate: Callable[[int], float]) -> SearchTrace:
    """Per plan state: the action taken, the other applicable actions, the heuristic value
    (the search's, or ``evaluate``'s for a plan state the search did not evaluate); and each
    dead end the search met, attached to the plan state its branch left from."""
    states = [task.init]
    for op in ops:
        states.append(task.apply(op, states[-1]))
    steps = []
    for op, state in zip(ops, states):
        sid = space.ids.get(state)
        value = space.h[sid] if sid is not None else None
        others = tuple(task.steps[o] for o in successors.applicable(state) if o != op)
        steps.append(TraceStep(task.to_state(state), task.steps[op], others,
                               evaluate(state) if value is None else value))
    on_plan: dict[int, int] = {}
    for i, state in enumerate(states[:-1]):
        sid = space.ids.get(state)
        if sid is not None:
            on_plan.setdefault(sid, i)
    dead_ends = []
    for sid, reason in space.dead_ends:
        branch, node = sid, sid
        while node not in on_plan:
            branch, node = node, space.parent[node]
        if branch == node:
            continue  # a plan state itself cannot be a dead end; defensive for the initial state
        dead_ends.append(DeadEnd(on_plan[node], task.steps[space.parent_op[branch]],
                                 task.to_state(space.bits[sid]), reason))
    dead_ends.sort(key=lambda d: d.at_step)
    return SearchTrace(tuple(steps), task.to_state(states[-1]), tuple(dead_ends))

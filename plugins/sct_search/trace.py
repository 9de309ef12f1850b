"""Turn a finished search into a :class:`SearchTrace` faithful to what the search did."""

from __future__ import annotations

from sct_sdk.grounding import CompiledTask, SuccessorGenerator
from sct_sdk.planners import DeadEnd, SearchTrace, TraceStep

from .space import SearchSpace


def build_trace(task: CompiledTask, successors: SuccessorGenerator, space: SearchSpace,
                path: list[int]) -> SearchTrace:
    """Per plan state: the action taken, the other applicable actions, the heuristic value;
    and each dead end the search met, attached to the plan state its branch left from."""
    steps = []
    for here, there in zip(path, path[1:]):
        op = space.parent_op[there]
        state = space.bits[here]
        others = tuple(task.steps[o] for o in successors.applicable(state) if o != op)
        steps.append(TraceStep(task.to_state(state), task.steps[op], others, space.h[here]))
    on_plan = {sid: i for i, sid in enumerate(path[:-1])}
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
    return SearchTrace(tuple(steps), task.to_state(space.bits[path[-1]]), tuple(dead_ends))

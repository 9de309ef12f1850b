"""Greedy action elimination (Nakhost & Müller 2010): shorten a satisficing plan afterwards.

For each step in turn, try the plan without it, also dropping every later step that no
longer applies; when the rest still reaches the goal (or rejoins the original states, after
which nothing changes) the shorter plan is kept.  Satisficing search with lookahead leaves
detours (a block stacked, unstacked and stacked elsewhere) that this removes in linear time
per step tried.

On an ADL task the steps are simulated with ``task.apply``: a step's conditional effects
depend on the state it meets, so each candidate is checked by simulating the whole rest of
the plan from the changed state (which this does anyway); rejoining the original states is
still final, as a state and the steps after it decide everything that follows.
"""

from __future__ import annotations

from sct_sdk.grounding import CompiledTask


def eliminate_actions(task: CompiledTask, ops: list[int]) -> list[int]:
    """A plan of a subset of ``ops`` (in order) that still reaches the goal; ``ops`` must be
    a valid plan.  No step of the result can be removed this way."""
    pre, neg, add, delete = task.pre, task.neg, task.add, task.delete
    strips, apply = task.is_strips, task.apply
    plan, states = list(ops), [task.init]
    for op in plan:
        states.append((states[-1] & ~delete[op]) | add[op] if strips else apply(op, states[-1]))
    i = 0
    while i < len(plan):
        state, kept, kept_states, rejoin = states[i], [], [], None
        for j in range(i + 1, len(plan)):
            op = plan[j]
            need = pre[op]
            if state & need == need and not state & neg[op]:
                state = (state & ~delete[op]) | add[op] if strips else apply(op, state)
                if state == states[j + 1]:
                    rejoin = j
                    break
                kept.append(op)
                kept_states.append(state)
        if rejoin is not None:  # from step ``rejoin`` on the plan is unchanged
            plan[i:rejoin] = kept
            states[i + 1:rejoin + 1] = kept_states
        elif task.is_goal(state):
            plan[i:] = kept
            states[i + 1:] = kept_states
        else:
            i += 1
    return plan

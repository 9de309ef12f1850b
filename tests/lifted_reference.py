"""An independent, deliberately naive model-level reference for planner tests.

It grounds nothing in advance: applicable actions are found by enumerating every typed
binding of every schema in the state at hand.  Slow, obvious, and sharing no code with
``sct_sdk.grounding``, so it can judge the compiled planner.
"""

from __future__ import annotations

import itertools
from collections import deque

from sct_sdk.model import Atom, Plan, Step, Task


def _value(term: str, binding: dict) -> str:
    return binding.get(term, term)


def _ground(atom: Atom, binding: dict) -> Atom:
    return Atom(atom.predicate, tuple(_value(t, binding) for t in atom.args))


def _bindings(task: Task, schema):
    domains = [[o for o, t in sorted(task.objects.items()) if task.domain.is_subtype(t, p.type)]
               for p in schema.parameters]
    for values in itertools.product(*domains):
        yield dict(zip((p.name for p in schema.parameters), values))


def _holds(schema, binding: dict, state: frozenset) -> bool:
    pre = schema.precondition
    return (all(_ground(a, binding) in state for a in pre.positive)
            and not any(_ground(a, binding) in state for a in pre.negative)
            and all(_value(x, binding) == _value(y, binding) for x, y in pre.equal)
            and all(_value(x, binding) != _value(y, binding) for x, y in pre.not_equal))


def applicable_steps(task: Task, state: frozenset) -> set[Step]:
    """Every ground action applicable in ``state`` (a full state: static atoms included)."""
    out = set()
    for schema in task.domain.actions.values():
        for binding in _bindings(task, schema):
            if _holds(schema, binding, state):
                out.add(Step(schema.name, tuple(binding[p.name] for p in schema.parameters)))
    return out


def apply_step(task: Task, state: frozenset, step: Step) -> tuple[frozenset, float] | None:
    """The successor state and the step's cost, or None when ``step`` is not applicable."""
    schema = task.domain.actions.get(step.name)
    if schema is None or len(step.args) != len(schema.parameters):
        return None
    binding = dict(zip((p.name for p in schema.parameters), step.args))
    if any(not task.domain.is_subtype(task.objects[v], p.type) for v, p in zip(step.args, schema.parameters)):
        return None
    if not _holds(schema, binding, state):
        return None
    new = (state - {_ground(a, binding) for a in schema.delete}) | {_ground(a, binding) for a in schema.add}
    if schema.cost is None:
        cost = 0.0 if task.domain.has_action_costs else 1.0
    elif isinstance(schema.cost, Atom):
        cost = float(task.problem.function_values[_ground(schema.cost, binding)])
    else:
        cost = float(schema.cost)
    return frozenset(new), cost


def is_goal(task: Task, state: frozenset) -> bool:
    goal = task.problem.goal
    return all(a in state for a in goal.positive) and not any(a in state for a in goal.negative)


def simulate(task: Task, plan: Plan) -> tuple[list[frozenset], float] | None:
    """States visited and total cost when every step applies and the goal holds at the end."""
    state, states, cost = task.problem.init, [task.problem.init], 0.0
    for step in plan:
        nxt = apply_step(task, state, step)
        if nxt is None:
            return None
        state, c = nxt
        cost += c
        states.append(state)
    return (states, cost) if is_goal(task, state) else None


def optimal_length(task: Task, limit: int = 200_000) -> int | None:
    """Shortest plan length by breadth-first search (None when no plan exists)."""
    start = task.problem.init
    depth = {start: 0}
    queue = deque([start])
    while queue:
        state = queue.popleft()
        if is_goal(task, state):
            return depth[state]
        for step in sorted(applicable_steps(task, state), key=str):
            nxt = apply_step(task, state, step)[0]
            if nxt not in depth:
                depth[nxt] = depth[state] + 1
                queue.append(nxt)
        assert len(depth) < limit, "reference BFS space too large for a test"
    return None

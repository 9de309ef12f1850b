"""ADL tasks built from the model classes, shared by the grounder, search and CoT tests, and a
breadth-first search that plans them by the compiled task's own ``apply``."""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping

from sct_sdk.grounding import CompiledTask, SuccessorGenerator
from sct_sdk.model import (
    ActionSchema, And, Atom, Condition, ConditionalEffect, Domain, Forall, Not, Parameter, PredicateDef, Problem,
    Step, Task,
)

P = Parameter


def A(predicate: str, *args: str) -> Atom:
    return Atom(predicate, tuple(args))


def briefcase_domain() -> Domain:
    """``move`` carries every object in the briefcase along (a conditional effect per object)."""
    carried = ConditionalEffect((P("?o", "obj"),), Condition((A("in", "?o"),)),
                                (A("at", "?o", "?t"),), (A("at", "?o", "?f"),))
    return Domain(
        "briefcase", (":adl",), {"object": None, "loc": "object", "obj": "object"}, {},
        {"at": PredicateDef("at", (P("?o", "obj"), P("?l", "loc"))), "bat": PredicateDef("bat", (P("?l", "loc"),)),
         "in": PredicateDef("in", (P("?o", "obj"),))},
        {},
        {"move": ActionSchema("move", (P("?f", "loc"), P("?t", "loc")),
                              Condition((A("bat", "?f"),), not_equal=(("?f", "?t"),)),
                              (A("bat", "?t"),), (A("bat", "?f"),), conditional=(carried,)),
         "put-in": ActionSchema("put-in", (P("?o", "obj"), P("?l", "loc")),
                                Condition((A("at", "?o", "?l"), A("bat", "?l")), (A("in", "?o"),)),
                                (A("in", "?o"),)),
         "take-out": ActionSchema("take-out", (P("?o", "obj"),), Condition((A("in", "?o"),)), (),
                                  (A("in", "?o"),))})


#: every object at home and out of the briefcase: one formula conjunct.
HOME_GOAL = Condition(formulas=(Forall((P("?o", "obj"),), And((A("at", "?o", "home"), Not(A("in", "?o"))))),))


def briefcase_task(goal: Condition = HOME_GOAL, starts: Mapping[str, str] | None = None) -> Task:
    """The briefcase at ``home``, each object at its start (``a`` at ``l1``, ``b`` at ``l2``)."""
    starts = {"a": "l1", "b": "l2"} if starts is None else starts
    objects = {**{o: "obj" for o in starts}, "home": "loc", **{loc: "loc" for loc in starts.values()}}
    init = frozenset({A("bat", "home"), *(A("at", o, loc) for o, loc in starts.items())})
    return Task(briefcase_domain(), Problem("fetch", "briefcase", objects, init, goal))


def bfs(c: CompiledTask) -> list[Step] | None:
    """A shortest plan by breadth-first search over ``apply`` (None: no plan)."""
    successors = SuccessorGenerator(c)
    parent: dict[int, tuple[int, int] | None] = {c.init: None}
    queue = deque([c.init])
    while queue:
        state = queue.popleft()
        if c.is_goal(state):
            plan = []
            while parent[state] is not None:
                state, op = parent[state]
                plan.append(c.steps[op])
            return plan[::-1]
        for op in successors.applicable(state):
            child = c.apply(op, state)
            if child not in parent:
                parent[child] = (state, op)
                queue.append(child)
    return None

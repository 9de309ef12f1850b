"""Problems and plans as JSON values (work units cross process boundaries as JSON), and the
canonical key that detects duplicate problems."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from sct_sdk.model import Atom, Condition, Plan, Problem, Step


def _atoms(atoms) -> list[list[str]]:
    return [[a.predicate, *a.args] for a in sorted(atoms)]


def _from_atoms(items: list[list[str]]) -> tuple[Atom, ...]:
    return tuple(Atom(p, tuple(args)) for p, *args in items)


def problem_to_json(problem: Problem) -> dict[str, Any]:
    """A STRIPS problem as plain JSON (function values and metrics are kept too)."""
    goal = problem.goal
    return {
        "name": problem.name,
        "domain": problem.domain_name,
        "objects": dict(sorted(problem.objects.items())),
        "init": _atoms(problem.init),
        "goal": {"positive": _atoms(goal.positive), "negative": _atoms(goal.negative),
                 "equal": [list(p) for p in goal.equal], "not_equal": [list(p) for p in goal.not_equal]},
        "functions": [[a.predicate, *a.args, v] for a, v in sorted(problem.function_values.items())],
        "metric": list(problem.metric) if problem.metric else None,
    }


def problem_from_json(data: dict[str, Any]) -> Problem:
    """The inverse of :func:`problem_to_json`."""
    goal = data["goal"]
    return Problem(
        name=data["name"],
        domain_name=data["domain"],
        objects=dict(data["objects"]),
        init=frozenset(_from_atoms(data["init"])),
        goal=Condition(_from_atoms(goal["positive"]), _from_atoms(goal["negative"]),
                       tuple(tuple(p) for p in goal["equal"]), tuple(tuple(p) for p in goal["not_equal"])),
        function_values={Atom(p, tuple(args)): float(v) for p, *args, v in data.get("functions", [])},
        metric=tuple(data["metric"]) if data.get("metric") else None,
    )


def plan_to_json(plan: Plan) -> list[list[str]]:
    return [step.as_list() for step in plan]


def plan_from_json(items: list[list[str]]) -> Plan:
    return Plan(tuple(Step(name, tuple(args)) for name, *args in items))


def problem_key(problem: Problem) -> str:
    """Identical for two problems with the same domain, objects, initial state and goal
    (whatever their names and the order of their atoms); different otherwise."""
    data = problem_to_json(problem)
    del data["name"]
    data["goal"] = {k: sorted(v) for k, v in data["goal"].items()}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:32]

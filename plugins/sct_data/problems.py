"""Problems and plans as JSON values (work units cross process boundaries as JSON), and the
canonical key that detects duplicate problems."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from sct_sdk.model import (
    And,
    Atom,
    Condition,
    Equals,
    Exists,
    Forall,
    Formula,
    Imply,
    Not,
    Or,
    Parameter,
    Plan,
    Problem,
    Step,
)


def _atoms(atoms) -> list[list[str]]:
    return [[a.predicate, *a.args] for a in sorted(atoms)]


def _from_atoms(items: list[list[str]]) -> tuple[Atom, ...]:
    return tuple(Atom(p, tuple(args)) for p, *args in items)


def formula_to_json(formula: Formula) -> list:
    """An ADL formula as a JSON list, its tag first: ``["atom", "on", "a", "b"]``, ``["=", x, y]``,
    ``["not", f]``, ``["and", f, ...]``, ``["or", f, ...]``, ``["imply", f, g]``,
    ``["forall", [["?o", "obj"], ...], f]`` (an ``either`` type is a list of names)."""
    if isinstance(formula, Atom):
        return ["atom", formula.predicate, *formula.args]
    if isinstance(formula, Equals):
        return ["=", formula.left, formula.right]
    if isinstance(formula, Not):
        return ["not", formula_to_json(formula.part)]
    if isinstance(formula, (And, Or)):
        return ["and" if isinstance(formula, And) else "or", *(formula_to_json(f) for f in formula.parts)]
    if isinstance(formula, Imply):
        return ["imply", formula_to_json(formula.condition), formula_to_json(formula.then)]
    if isinstance(formula, (Exists, Forall)):
        variables = [[p.name, p.type if isinstance(p.type, str) else list(p.type)] for p in formula.parameters]
        return ["exists" if isinstance(formula, Exists) else "forall", variables, formula_to_json(formula.body)]
    raise TypeError(f"not a formula: {formula!r}")


def formula_from_json(data: list) -> Formula:
    """The inverse of :func:`formula_to_json`."""
    tag, *rest = data
    if tag == "atom":
        return Atom(rest[0], tuple(rest[1:]))
    if tag == "=":
        return Equals(rest[0], rest[1])
    if tag == "not":
        return Not(formula_from_json(rest[0]))
    if tag in ("and", "or"):
        return (And if tag == "and" else Or)(tuple(formula_from_json(f) for f in rest))
    if tag == "imply":
        return Imply(formula_from_json(rest[0]), formula_from_json(rest[1]))
    if tag in ("exists", "forall"):
        parameters = tuple(Parameter(name, t if isinstance(t, str) else tuple(t)) for name, t in rest[0])
        return (Exists if tag == "exists" else Forall)(parameters, formula_from_json(rest[1]))
    raise ValueError(f"not a formula in JSON: {data!r}")


def problem_to_json(problem: Problem) -> dict[str, Any]:
    """A problem as plain JSON (function values and metrics are kept too; an ADL goal's
    formulas are under ``goal.formulas``, a key only such a goal has)."""
    goal = problem.goal
    goal_json: dict[str, Any] = {
        "positive": _atoms(goal.positive), "negative": _atoms(goal.negative),
        "equal": [list(p) for p in goal.equal], "not_equal": [list(p) for p in goal.not_equal]}
    if goal.formulas:
        goal_json["formulas"] = [formula_to_json(f) for f in goal.formulas]
    return {
        "name": problem.name,
        "domain": problem.domain_name,
        "objects": dict(sorted(problem.objects.items())),
        "init": _atoms(problem.init),
        "goal": goal_json,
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
                       tuple(tuple(p) for p in goal["equal"]), tuple(tuple(p) for p in goal["not_equal"]),
                       tuple(formula_from_json(f) for f in goal.get("formulas", ()))),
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
    data["goal"] = {k: sorted(v, key=json.dumps) if k == "formulas" else sorted(v) for k, v in data["goal"].items()}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:32]

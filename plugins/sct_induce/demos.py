"""The input of domain induction: a task description, demonstrations and test problems.

A demonstrations file is JSON (``docs/induction.md`` has the full format)::

    {"description": "...",                       # optional task description
     "predicates": {"on": 2, "clear": 1},        # optional observation vocabulary (name -> arity)
     "demonstrations": [
       {"name": "demo-1",
        "objects": {"a": "block", "t": "table"},  # or ["a", "t"] (untyped); optional
        "steps": [{"state": [["on", "a", "b"], ...], "action": ["unstack", "a", "b"]}, ...],
        "final_state": [...],                     # the state after the last action
        "goal": [...]}],                          # optional; default: atoms true at the end only
     "problems": [{"name": "p1", "objects": ..., "init": [...], "goal": [...]}]}  # optional

A single demonstration object or a JSON list of them is accepted too.  Atoms and actions
are lists (``["on", "a", "b"]``) or PDDL strings (``"(on a b)"``); names are lower-cased.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Mapping

from sct_sdk.errors import SctError
from sct_sdk.model import Atom, State, Step

if TYPE_CHECKING:
    from sct_sdk.host import Sct
    from sct_sdk.model import Plan, Task


class InputError(SctError):
    """A demonstrations file or description that cannot be used (exit code 2)."""


@dataclass(frozen=True)
class TestProblem:
    """A problem every induced domain must be able to state and solve."""

    name: str
    #: object name -> type name, or ``None`` when the input gives no type.
    objects: Mapping[str, str | None]
    init: State
    goal: tuple[Atom, ...]
    #: atoms the goal requires false (sampled problems may have them).
    goal_negative: tuple[Atom, ...] = ()


@dataclass(frozen=True)
class Demonstration:
    """An observed trajectory: ``states[i]`` holds before ``actions[i]``, ``states[-1]`` at the end."""

    name: str
    objects: Mapping[str, str | None]
    states: tuple[State, ...]
    actions: tuple[Step, ...]
    goal: tuple[Atom, ...]

    def as_problem(self) -> TestProblem:
        """The demonstrated task: from the first observed state to the demonstration's goal."""
        return TestProblem(self.name, self.objects, self.states[0], self.goal)


@dataclass(frozen=True)
class InductionInput:
    """Everything induction learns from and checks against."""

    description: str = ""
    demonstrations: tuple[Demonstration, ...] = ()
    problems: tuple[TestProblem, ...] = ()
    #: the observed predicates: name -> arity (declared, or read off the observed atoms).
    vocabulary: Mapping[str, int] = field(default_factory=dict)

    def test_problems(self) -> tuple[TestProblem, ...]:
        """The demonstrated tasks followed by the extra problems."""
        return tuple(d.as_problem() for d in self.demonstrations) + self.problems


def load_input(description: str = "", demos_text: str | None = None, source: str = "<demos>") -> InductionInput:
    """Read a demonstrations file (JSON text) and merge a task description into it."""
    if demos_text is None:
        if not description.strip():
            raise InputError("nothing to induce a domain from: give a task description and/or demonstrations")
        return InductionInput(description=description.strip())
    try:
        data = json.loads(demos_text)
    except json.JSONDecodeError as exc:
        raise InputError(f"{source}:{exc.lineno}:{exc.colno}: not valid JSON: {exc.msg}") from None
    return _Reader(source).read(data, description)


class _Reader:
    """Turns decoded JSON into an ``InductionInput``; every error names where it is."""

    def __init__(self, source: str):
        self.source = source
        self.arity: dict[str, int] = {}

    def fail(self, where: str, message: str) -> InputError:
        return InputError(f"{self.source}: {where}: {message}")

    def read(self, data: Any, description: str) -> InductionInput:
        if isinstance(data, list):
            data = {"demonstrations": data}
        elif isinstance(data, dict) and "steps" in data:
            data = {"demonstrations": [data]}
        if not isinstance(data, dict):
            raise self.fail("top level", "expected an object with 'demonstrations' or a list of demonstrations")
        declared = data.get("predicates", {})
        if not isinstance(declared, dict):
            raise self.fail("predicates", "expected name -> arity")
        for name, arity in declared.items():
            if not isinstance(arity, int) or arity < 0:
                raise self.fail(f"predicates.{name}", f"arity must be a non-negative integer, got {arity!r}")
            self.arity[name.lower()] = arity
        listed = self.expect_list(data.get("demonstrations", []), "demonstrations", "a list")
        demos = tuple(self.demonstration(d, i) for i, d in enumerate(listed))
        problems = tuple(self.problem(p, i)
                         for i, p in enumerate(self.expect_list(data.get("problems", []), "problems", "a list")))
        text = "\n\n".join(t.strip() for t in (description, str(data.get("description", ""))) if t.strip())
        if not demos and not problems and not text:
            raise self.fail("top level", "no demonstrations, problems or description")
        names = [d.name for d in demos] + [p.name for p in problems]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise self.fail("names", f"demonstrations and problems need distinct names: {', '.join(duplicates)}")
        return InductionInput(text, demos, problems, dict(self.arity))

    def demonstration(self, data: Any, index: int) -> Demonstration:
        where = f"demonstrations[{index}]"
        if not isinstance(data, dict):
            raise self.fail(where, "expected an object with 'steps'")
        steps = self.expect_list(data.get("steps"), f"{where}.steps", "a non-empty list of steps")
        if not steps:
            raise self.fail(f"{where}.steps", "expected a non-empty list of steps")
        states, actions = [], []
        for i, step in enumerate(steps):
            at = f"{where}.steps[{i}]"
            if not isinstance(step, dict) or "state" not in step:
                raise self.fail(at, "expected an object with 'state' and 'action'")
            states.append(self.state(step["state"], f"{at}.state"))
            if "action" in step:
                actions.append(self.step(step["action"], f"{at}.action"))
            elif i != len(steps) - 1:
                raise self.fail(at, "only the last step may omit 'action' (it then gives the final state)")
        if "final_state" in data:
            if len(states) != len(actions):
                raise self.fail(where, "'final_state' given but the last step has no action")
            states.append(self.state(data["final_state"], f"{where}.final_state"))
        if len(states) != len(actions) + 1 or not actions:
            raise self.fail(where, "needs 'final_state' (the state after the last action) and at least one action")
        goal = (self.atoms(data["goal"], f"{where}.goal") if "goal" in data
                else tuple(sorted(states[-1] - states[0])) or tuple(sorted(states[-1])))
        atoms = set().union(*states) | set(goal)
        objects = self.objects(data.get("objects"), f"{where}.objects", atoms, actions)
        name = str(data.get("name") or f"demo-{index + 1}").lower()
        return Demonstration(name, objects, tuple(states), tuple(actions), goal)

    def problem(self, data: Any, index: int) -> TestProblem:
        where = f"problems[{index}]"
        if not isinstance(data, dict) or "init" not in data or "goal" not in data:
            raise self.fail(where, "expected an object with 'init' and 'goal'")
        init = self.state(data["init"], f"{where}.init")
        goal = self.atoms(data["goal"], f"{where}.goal")
        objects = self.objects(data.get("objects"), f"{where}.objects", set(init) | set(goal), [])
        return TestProblem(str(data.get("name") or f"problem-{index + 1}").lower(), objects, init, goal)

    def state(self, data: Any, where: str) -> State:
        return frozenset(self.atoms(data, where))

    def atoms(self, data: Any, where: str) -> tuple[Atom, ...]:
        out = []
        for i, item in enumerate(self.expect_list(data, where, "a list of atoms")):
            name, args = self.symbol(item, f"{where}[{i}]", "[predicate, arg, ...] or '(p a b)'")
            known = self.arity.setdefault(name, len(args))
            if known != len(args):
                raise self.fail(f"{where}[{i}]", f"'{name}' has {len(args)} argument(s) here and {known} elsewhere")
            out.append(Atom(name, args))
        return tuple(out)

    def step(self, data: Any, where: str) -> Step:
        name, args = self.symbol(data, where, "[action, arg, ...] or '(a x y)'")
        return Step(name, args)

    def objects(self, data: Any, where: str, atoms: set[Atom], actions: list[Step]) -> dict[str, str | None]:
        if data is None:
            declared: dict[str, str | None] = {}
        elif isinstance(data, list):
            declared = {str(o).lower(): None for o in data}
        elif isinstance(data, dict):
            declared = {str(o).lower(): (str(t).lower() if t else None) for o, t in data.items()}
        else:
            raise self.fail(where, "expected a list of names or an object of name -> type")
        used = {a for atom in atoms for a in atom.args} | {a for s in actions for a in s.args}
        undeclared = sorted(used - set(declared))
        if data is not None and undeclared:
            raise self.fail(where, f"objects used but not listed: {', '.join(undeclared)}")
        return declared or {o: None for o in sorted(used)}


    def expect_list(self, value: Any, where: str, what: str) -> list:
        if not isinstance(value, list):
            raise self.fail(where, f"expected {what}")
        return value

    def symbol(self, item: Any, where: str, what: str) -> tuple[str, tuple[str, ...]]:
        """``["on", "a", "b"]`` or ``"(on a b)"`` -> ``("on", ("a", "b"))``, lower-cased."""
        parts = _parts(item)
        if not parts or any(not p or "(" in p or ")" in p for p in parts):
            raise self.fail(where, f"expected {what}, got {item!r}")
        return parts[0].lower(), tuple(p.lower() for p in parts[1:])


def _parts(item: Any) -> list[str] | None:
    if isinstance(item, str):
        text = item.strip()
        return text[1:-1].split() if text.startswith("(") and text.endswith(")") else None
    if isinstance(item, list) and all(isinstance(p, (str, int)) for p in item):
        return [str(p) for p in item]
    return None

def record_demonstration(sct: "Sct", task: "Task", plan: "Plan", name: str, typed: bool = True) -> dict:
    """A demonstration (JSON form) of ``plan`` executed in a known ``task``: the observed
    states are the validator's, every predicate observed (derived ones of an ADL domain too:
    the validator's states hold the basic atoms, the derived ones are computed here); raises
    ``InputError`` if a step fails."""
    result = sct.validate(task, plan)
    if not result.valid:
        raise InputError(f"cannot record '{name}': {result.first_failure.reason}")
    objects = task.objects
    states = list(result.states)
    if task.domain.axioms:
        from sct_sdk.formulas import ObjectIndex, derive

        objects_of = ObjectIndex.of(task)
        states = [derive(state, task.domain, objects_of) for state in states]
    return {
        "name": name,
        "objects": {o: t for o, t in sorted(objects.items())} if typed else sorted(objects),
        "steps": [{"state": [[a.predicate, *a.args] for a in sorted(state)], "action": step.as_list()}
                  for state, step in zip(states, plan.steps)],
        "final_state": [[a.predicate, *a.args] for a in sorted(states[-1])],
    }

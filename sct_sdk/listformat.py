"""The paper's list format for atoms, states, conditions and plans, and its ``<FINAL>`` rule.

An atom ``(on a b)`` is ``[on, a, b]``, a state ``[[clear, a], [on, a, b]]``, a plan
``[[unstack, c, b], [stack, c, d]]``.  Reading these (with object resolution against a task)
is the PDDL plugin's job (``sct_pddl.plan_formats``); writing them is shared by every stage.
"""

from __future__ import annotations

import re
from typing import Iterable, Mapping

from .model import ROOT_TYPE, And, Atom, Condition, Equals, Exists, Forall, Formula, Imply, Not, Or, Parameter, Plan, Step

#: how objects are written: PDDL name -> list-format term (names not in it are written as they are)
Names = Mapping[str, str]

_NUMBERED = re.compile(r"^([^\d]+)(0|[1-9]\d*)$")

#: The last match counts; the pattern admits no nested opening tag inside the capture.
FINAL_PATTERN = re.compile(r"<FINAL>((?:(?!<FINAL>).)*?)</FINAL>", re.DOTALL)
REASON_PATTERN = re.compile(r"<REASON>((?:(?!<REASON>).)*?)</REASON>", re.DOTALL)


def extract_final(text: str) -> str | None:
    """The content of the last ``<FINAL>...</FINAL>`` in ``text``, or ``None``: the last match of
    ``FINAL_PATTERN``, found with a few string searches instead of the regular expression's
    look-ahead at every character.  That match opens at the last ``<FINAL>`` before the last
    ``</FINAL>`` and closes at the first ``</FINAL>`` after it."""
    close = text.rfind("</FINAL>")
    start = text.rfind("<FINAL>", 0, close) if close >= 0 else -1
    if start < 0:
        return None
    start += len("<FINAL>")
    return text[start:text.find("</FINAL>", start)]


def paper_names(objects: Iterable[str]) -> dict[str, str]:
    """The paper's integer names when they are unambiguous, else no renaming (``{}``).

    The paper writes Blocksworld objects as integers (``[unstack, 3, 7, 0]`` for
    ``(unstack b3 b7 r0)``).  When every object is a name without digits followed by a number
    (no leading zeros) and no two objects share a number, each is written as its number; the
    plan readers resolve such numbers back to the objects (``sct_pddl.object_names``).
    Otherwise (``cup1`` and ``box1`` share ``1``, ``rooma`` has none) objects keep their names.
    """
    names: dict[str, str] = {}
    for obj in objects:
        match = _NUMBERED.match(obj)
        if match is None or match.group(2) in names.values():
            return {}
        names[obj] = match.group(2)
    return names


def _term(term: str, names: Names | None) -> str:
    return names.get(term, term) if names else term


def format_atom(atom: Atom, names: Names | None = None) -> str:
    """``(on a b)`` -> ``[on, a, b]`` (objects renamed by ``names``, if given)."""
    return "[" + ", ".join((atom.predicate, *(_term(a, names) for a in atom.args))) + "]"


def format_step(step: Step, names: Names | None = None) -> str:
    """``(unstack c b)`` -> ``[unstack, c, b]``."""
    return "[" + ", ".join((step.name, *(_term(a, names) for a in step.args))) + "]"


def format_state(atoms: Iterable[Atom], names: Names | None = None) -> str:
    """A set of atoms, sorted so the text does not depend on set order."""
    return "[" + ", ".join(format_atom(a, names) for a in sorted(atoms)) + "]"


def format_plan(plan: Plan | Iterable[Step], names: Names | None = None) -> str:
    """A plan, step by step."""
    return "[" + ", ".join(format_step(s, names) for s in plan) + "]"


def format_formula(formula: Formula, names: Names | None = None) -> str:
    """An ADL formula in list notation, its connective first: ``[on, a, b]``, ``[not, f]``,
    ``[=, a, b]``, ``[and, f, ...]``, ``[or, f, ...]``, ``[imply, f, g]``, and the quantifiers
    with their typed variables, ``[forall, [?o - ball], f]`` (an untyped variable is bare)."""
    if isinstance(formula, Atom):
        return format_atom(formula, names)
    if isinstance(formula, Not):
        return f"[not, {format_formula(formula.part, names)}]"
    if isinstance(formula, Equals):
        return f"[=, {_term(formula.left, names)}, {_term(formula.right, names)}]"
    if isinstance(formula, (And, Or)):
        head = "and" if isinstance(formula, And) else "or"
        return "[" + ", ".join((head, *(format_formula(f, names) for f in formula.parts))) + "]"
    if isinstance(formula, Imply):
        return f"[imply, {format_formula(formula.condition, names)}, {format_formula(formula.then, names)}]"
    if isinstance(formula, (Exists, Forall)):
        head = "exists" if isinstance(formula, Exists) else "forall"
        return f"[{head}, {format_parameters(formula.parameters)}, {format_formula(formula.body, names)}]"
    raise TypeError(f"not a formula: {formula!r}")


def format_parameters(parameters: Iterable[Parameter]) -> str:
    """Typed variables as a quantifier lists them: ``[?o - ball, ?r]`` (an untyped one is bare)."""
    return "[" + ", ".join(_typed_variable(p.name, p.type) for p in parameters) + "]"


def _typed_variable(name: str, type_ref) -> str:
    if type_ref == ROOT_TYPE:
        return name
    return f"{name} - " + (type_ref if isinstance(type_ref, str) else "[either, " + ", ".join(type_ref) + "]")


def format_condition(condition: Condition, names: Names | None = None) -> str:
    """A goal or precondition: atoms as in states, a negated literal as ``[not, [on, a, b]]``,
    and (ADL) every other conjunct as :func:`format_formula` writes it."""
    items = [format_atom(a, names) for a in condition.positive]
    items += [f"[not, {format_atom(a, names)}]" for a in condition.negative]
    items += [f"[=, {_term(x, names)}, {_term(y, names)}]" for x, y in condition.equal]
    items += [f"[not, [=, {_term(x, names)}, {_term(y, names)}]]" for x, y in condition.not_equal]
    items += [format_formula(f, names) for f in condition.formulas]
    return "[" + ", ".join(items) + "]"

"""The paper's list format for atoms, states, conditions and plans, and its ``<FINAL>`` rule.

An atom ``(on a b)`` is ``[on, a, b]``, a state ``[[clear, a], [on, a, b]]``, a plan
``[[unstack, c, b], [stack, c, d]]``.  Reading these (with object resolution against a task)
is the PDDL plugin's job (``sct_pddl.plan_formats``); writing them is shared by every stage.
"""

from __future__ import annotations

import re
from typing import Iterable, Mapping

from .model import Atom, Condition, Plan, Step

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


def format_condition(condition: Condition, names: Names | None = None) -> str:
    """A goal or precondition: atoms as in states, a negated literal as ``[not, [on, a, b]]``."""
    items = [format_atom(a, names) for a in condition.positive]
    items += [f"[not, {format_atom(a, names)}]" for a in condition.negative]
    items += [f"[=, {_term(x, names)}, {_term(y, names)}]" for x, y in condition.equal]
    items += [f"[not, [=, {_term(x, names)}, {_term(y, names)}]]" for x, y in condition.not_equal]
    return "[" + ", ".join(items) + "]"

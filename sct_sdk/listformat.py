"""The paper's list format for atoms, states, conditions and plans, and its ``<FINAL>`` rule.

An atom ``(on a b)`` is ``[on, a, b]``, a state ``[[clear, a], [on, a, b]]``, a plan
``[[unstack, c, b], [stack, c, d]]``.  Reading these (with object resolution against a task)
is the PDDL plugin's job (``sct_pddl.plan_formats``); writing them is shared by every stage.
"""

from __future__ import annotations

import re
from typing import Iterable

from .model import Atom, Condition, Plan, Step

#: The last match counts; the pattern admits no nested opening tag inside the capture.
FINAL_PATTERN = re.compile(r"<FINAL>((?:(?!<FINAL>).)*?)</FINAL>", re.DOTALL)
REASON_PATTERN = re.compile(r"<REASON>((?:(?!<REASON>).)*?)</REASON>", re.DOTALL)


def extract_final(text: str) -> str | None:
    """The content of the last ``<FINAL>...</FINAL>`` in ``text``, or ``None``."""
    matches = FINAL_PATTERN.findall(text)
    return matches[-1] if matches else None


def format_atom(atom: Atom) -> str:
    """``(on a b)`` -> ``[on, a, b]``."""
    return "[" + ", ".join((atom.predicate, *atom.args)) + "]"


def format_step(step: Step) -> str:
    """``(unstack c b)`` -> ``[unstack, c, b]``."""
    return "[" + ", ".join(step.as_list()) + "]"


def format_state(atoms: Iterable[Atom]) -> str:
    """A set of atoms, sorted so the text does not depend on set order."""
    return "[" + ", ".join(format_atom(a) for a in sorted(atoms)) + "]"


def format_plan(plan: Plan | Iterable[Step]) -> str:
    """A plan, step by step."""
    return "[" + ", ".join(format_step(s) for s in plan) + "]"


def format_condition(condition: Condition) -> str:
    """A goal or precondition: atoms as in states, a negated literal as ``[not, [on, a, b]]``."""
    items = [format_atom(a) for a in condition.positive]
    items += [f"[not, {format_atom(a)}]" for a in condition.negative]
    items += [f"[=, {x}, {y}]" for x, y in condition.equal]
    items += [f"[not, [=, {x}, {y}]]" for x, y in condition.not_equal]
    return "[" + ", ".join(items) + "]"

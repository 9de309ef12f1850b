"""ADL formulas over the writers' states: bound to a step's arguments, evaluated in a state
(``sct_sdk.formulas``: closed world, quantifiers over the task's objects of the variables'
types) and read for the atoms a formula relies on in a state (for causal links).

Derived atoms must be in the state already (the writers' states carry the domain's derived
atoms; :mod:`.dynamics` computes them); the grounder's generated derived predicates (``@...``)
never occur here: formulas are the domain's and the problem's own.
"""

from __future__ import annotations

from typing import Mapping

from sct_sdk.formulas import ObjectsOf, bindings, holds as _holds, substitute
from sct_sdk.model import And, Atom, Condition, ConditionalEffect, Exists, Forall, Formula, Imply, Not, Or, State

__all__ = ["bind_condition", "bind_effect", "failing", "holds", "substitute", "supports"]


def holds(formula: Formula, state: State, objects_of: ObjectsOf) -> bool:
    """True when the ground ``formula`` holds in ``state`` (``objects_of``: an ``ObjectIndex``)."""
    return _holds(formula, state, {}, objects_of)


def failing(condition: Condition, state: State, objects_of: ObjectsOf) -> list[Formula]:
    """The conjuncts of a ground ``condition`` that do not hold in ``state``, in condition order."""
    return [f for f in condition.conjuncts() if not _holds(f, state, {}, objects_of)]


def supports(formula: Formula, state: State, objects_of: ObjectsOf) -> tuple[list[Atom], list[Atom]]:
    """The atoms a ground ``formula`` relies on in ``state``: those that occur in it unnegated
    and hold, and those that occur negated and do not hold (quantifiers expanded over the
    objects; ``imply`` read as ``(or (not a) b)``).  In order of occurrence, without repeats."""
    positive: dict[Atom, None] = {}
    negative: dict[Atom, None] = {}

    def walk(f: Formula, polarity: bool) -> None:
        if isinstance(f, Atom):
            if polarity and f in state:
                positive[f] = None
            elif not polarity and f not in state:
                negative[f] = None
        elif isinstance(f, Not):
            walk(f.part, not polarity)
        elif isinstance(f, (And, Or)):
            for part in f.parts:
                walk(part, polarity)
        elif isinstance(f, Imply):
            walk(f.condition, not polarity)
            walk(f.then, polarity)
        elif isinstance(f, (Exists, Forall)):
            for b in bindings(f.parameters, {}, objects_of):
                walk(substitute(f.body, b), polarity)

    walk(formula, True)
    return list(positive), list(negative)


def bind_condition(condition: Condition, binding: Mapping[str, str]) -> Condition:
    """``condition`` with its free variables replaced as ``binding`` maps them."""
    term = lambda t: binding.get(t, t)  # noqa: E731
    return Condition(
        tuple(a.substitute(binding) for a in condition.positive), tuple(a.substitute(binding) for a in condition.negative),
        tuple((term(x), term(y)) for x, y in condition.equal), tuple((term(x), term(y)) for x, y in condition.not_equal),
        tuple(substitute(f, binding) for f in condition.formulas))


def bind_effect(effect: ConditionalEffect, binding: Mapping[str, str]) -> ConditionalEffect:
    """A conditional effect with the action's arguments bound (its own variables stay free)."""
    inner = {k: v for k, v in binding.items() if k not in {p.name for p in effect.parameters}}
    return ConditionalEffect(effect.parameters, bind_condition(effect.condition, inner),
                             tuple(a.substitute(inner) for a in effect.add), tuple(a.substitute(inner) for a in effect.delete))

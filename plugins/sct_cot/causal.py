"""Causal links of a plan: which effect of which step a later precondition or a goal consumes."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from sct_sdk.model import Atom, Condition, Formula, State

from .actions import GroundStep


@dataclass(frozen=True)
class Link:
    """Step ``producer`` made ``atom`` true (false when ``negated``) and ``consumer`` relies on it.

    ``consumer`` is a step index, or ``None`` for the goal.
    """

    producer: int
    consumer: int | None
    atom: Atom
    negated: bool = False


def causal_links(steps: list[GroundStep], states: list[State], goal: Condition,
                 supports: Callable[[Formula, State], tuple[list[Atom], list[Atom]]] | None = None) -> list[Link]:
    """Every link of a valid plan, ``states[i]`` being the state before step ``i``.

    The producer of a literal is the last step before the consumer that changed it to the
    value the consumer needs; literals that hold from the initial state on have no producer.
    A step changes exactly the atoms in which the states before and after it differ (with ADL:
    the conditional effects that fired and the derived atoms that followed).  ``supports``
    (ADL) gives the atoms an ADL formula of a precondition or of the goal relies on in a state
    (true ones, false ones): they are consumed as the literals are.
    """
    made_true: dict[Atom, int] = {}
    made_false: dict[Atom, int] = {}
    links: list[Link] = []

    def consume(consumer: int | None, positive, negative, formulas, state: State) -> None:
        if supports is not None:
            positive, negative = list(positive), list(negative)
            for formula in formulas:
                true, false = supports(formula, state)
                positive += true
                negative += false
        links.extend(Link(made_true[a], consumer, a) for a in positive if a in made_true)
        links.extend(Link(made_false[a], consumer, a, True) for a in negative if a in made_false)

    for index, step in enumerate(steps):
        before, after = states[index], states[index + 1]
        consume(index, step.pre, step.neg, step.formulas, before)
        for atom in after - before:
            made_true[atom] = index
            made_false.pop(atom, None)
        for atom in before - after:
            made_false[atom] = index
            made_true.pop(atom, None)
    consume(None, goal.positive, goal.negative, goal.formulas, states[-1])
    # by producer, then the consumers in plan order, the goal last
    return sorted(set(links), key=lambda k: (k.producer, k.consumer is None, k.consumer or 0, k.atom, k.negated))

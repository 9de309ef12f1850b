"""Causal links of a plan: which effect of which step a later precondition or a goal consumes."""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.model import Atom, Condition, State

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


def causal_links(steps: list[GroundStep], states: list[State], goal: Condition) -> list[Link]:
    """Every link of a valid plan, ``states[i]`` being the state before step ``i``.

    The producer of a literal is the last step before the consumer that changed it to the
    value the consumer needs; literals that hold from the initial state on have no producer.
    """
    made_true: dict[Atom, int] = {}
    made_false: dict[Atom, int] = {}
    links: list[Link] = []

    def consume(consumer: int | None, positive, negative) -> None:
        links.extend(Link(made_true[a], consumer, a) for a in positive if a in made_true)
        links.extend(Link(made_false[a], consumer, a, True) for a in negative if a in made_false)

    for index, step in enumerate(steps):
        consume(index, step.pre, step.neg)
        before, after = states[index], states[index + 1]
        for atom in step.add:
            if atom not in before:
                made_true[atom] = index
                made_false.pop(atom, None)
        for atom in step.delete:
            if atom in before and atom not in after:
                made_false[atom] = index
                made_true.pop(atom, None)
    consume(None, goal.positive, goal.negative)
    # by producer, then the consumers in plan order, the goal last
    return sorted(set(links), key=lambda k: (k.producer, k.consumer is None, k.consumer or 0, k.atom, k.negated))

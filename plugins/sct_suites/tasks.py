"""The problems the task families write (the contract of a family is ``sct_sdk.suites.TaskFamily``)."""

from __future__ import annotations

from typing import Iterable

from sct_sdk.model import Atom, Condition, Problem


def make_problem(name: str, domain_name: str, objects: Iterable[str], init: Iterable[Atom],
                 goal: Iterable[Atom]) -> Problem:
    """An untyped STRIPS problem with a conjunctive positive goal (atoms sorted)."""
    return Problem(
        name=name,
        domain_name=domain_name,
        objects={o: "object" for o in objects},
        init=frozenset(init),
        goal=Condition(positive=tuple(sorted(set(goal)))),
    )

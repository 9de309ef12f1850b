"""A generated problem with its optimal plan, and the contract of the task families."""

from __future__ import annotations

import random
from dataclasses import dataclass
from typing import Iterable, Protocol

from sct_sdk.model import Atom, Condition, Plan, Problem


@dataclass(frozen=True)
class CertifiedTask:
    """A problem, one optimal plan, and how optimality was established."""

    family: str
    problem: Problem
    plan: Plan
    #: the optimality certificate, e.g. ``"gupta-nau"`` (see docs/suites.md).
    method: str

    @property
    def length(self) -> int:
        return len(self.plan)


class TaskFamily(Protocol):
    """Random tasks of one kind, each certified optimal, aimed at a plan length."""

    name: str
    #: the PDDL domain file (in ``sct_suites/domains``) the tasks are written for.
    domain_file: str
    #: the optimal lengths this family can produce.
    min_length: int
    max_length: int
    #: ``"int"`` when the list format writes objects as integers (Blocksworld), else ``"name"``.
    list_objects: str

    def draw(self, rng: random.Random, target: int) -> CertifiedTask:
        """A random task whose optimal length is near ``target`` (not necessarily equal)."""
        ...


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

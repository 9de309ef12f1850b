"""Perception noise (the experiment's ``rule + noise`` rows): perceived atoms dropped, false
atoms added, arguments swapped, each at its rate, from a seed.  Known facts are never touched."""

from __future__ import annotations

import random
from dataclasses import dataclass, fields

from sct_sdk.errors import SctError
from sct_sdk.model import Atom, State, Task

from .vocabulary import known_facts, perceivable_predicates

#: draws tried for a false atom that is not already perceived
ATTEMPTS = 20


@dataclass(frozen=True)
class PerceptionNoise:
    """``drop``: each perceived atom is missed with this probability; ``add``: after each perceived
    atom, a false one (a perceivable predicate over the task's objects) appears with this
    probability; ``swap``: each perceived atom of two or more arguments has two of them swapped
    with this probability.  ``seed`` and the ``trial`` of ``apply`` fix the draws."""

    drop: float = 0.0
    add: float = 0.0
    swap: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("drop", "add", "swap"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise SctError(f"perception noise '{name}': {value!r} is not a rate in [0, 1]")

    @classmethod
    def parse(cls, text: str) -> "PerceptionNoise":
        """``"drop=0.1,add=0.05,swap=0.05,seed=3"`` (any subset) as noise."""
        values: dict[str, float | int] = {}
        allowed = [f.name for f in fields(cls)]
        for part in filter(None, (p.strip() for p in text.split(","))):
            name, sep, value = part.partition("=")
            if not sep or name.strip() not in allowed:
                raise SctError(f"perception noise {part!r}: write NAME=VALUE with NAME one of {', '.join(allowed)}")
            try:
                values[name.strip()] = int(value) if name.strip() == "seed" else float(value)
            except ValueError:
                raise SctError(f"perception noise {part!r}: {value.strip()!r} is not a number") from None
        return cls(**values)

    def apply(self, state: State, task: Task, trial: int = 0) -> State:
        """``state`` as a noisy perception of it would read it."""
        known = known_facts(task)
        perceived = sorted(atom for atom in state if atom not in known)
        rng = random.Random(f"perception-noise/{self.seed}/{trial}")
        out: set[Atom] = set()
        for atom in perceived:
            if rng.random() < self.drop:
                continue
            if len(atom.args) >= 2 and rng.random() < self.swap:
                args = list(atom.args)
                i, j = rng.sample(range(len(args)), 2)
                args[i], args[j] = args[j], args[i]
                atom = Atom(atom.predicate, tuple(args))
            out.add(atom)
        for _ in perceived:
            if rng.random() < self.add:
                false = _false_atom(rng, task, out | set(state))
                if false is not None:
                    out.add(false)
        return frozenset(known | out)


def _false_atom(rng: random.Random, task: Task, present: set[Atom]) -> Atom | None:
    predicates = perceivable_predicates(task.domain)
    objects = sorted(task.objects)
    for _ in range(ATTEMPTS):
        definition = task.domain.predicates[rng.choice(predicates)]
        args = []
        for parameter in definition.parameters:
            fitting = [o for o in objects if task.domain.is_subtype(task.objects[o], parameter.type)]
            if not fitting:
                break
            args.append(rng.choice(fitting))
        else:
            atom = Atom(definition.name, tuple(args))
            if atom not in present:
                return atom
    return None

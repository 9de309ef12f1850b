"""State an input problem in a candidate domain's terms: objects typed, atoms restricted.

Rules (``docs/induction.md``):

- Initial state: the observed atoms whose predicate the domain declares; predicates the
  domain declares but the input never observes start false.  Atoms of a derived predicate
  (ADL ``:derived``) are left out: the domain's rules compute them (and replay compares them).
- Goal: every goal atom must use a declared predicate with the declared arity.
- Object types: an untyped domain takes every object as ``object``.  A typed domain must
  declare the type the input gives an object; an object the input leaves untyped gets the
  most specific type the domain's action parameters demand of it in the demonstrated actions
  (an object name stands for the same object throughout the input; ``object`` when no
  action demands a type).  Objects named like domain constants are the constants.
"""

from __future__ import annotations

from typing import Iterable

from sct_sdk.model import ROOT_TYPE, Atom, Condition, Domain, Problem, State, Step

from .demos import TestProblem


class Mismatch(Exception):
    """The input cannot be stated in the candidate domain; the message says why."""


def is_typed(domain: Domain) -> bool:
    return any(t != ROOT_TYPE for t in domain.types)


def build_problem(domain: Domain, spec: TestProblem, actions: Iterable[Step] = ()) -> Problem:
    """The ``Problem`` of ``domain`` for ``spec``; ``actions`` (the demonstrated ones) type untyped objects."""
    objects = _typed_objects(domain, spec, tuple(actions))
    derived = domain.derived
    for atom in spec.init:
        if atom.predicate in domain.predicates:
            _check_arity(domain, atom, "observed atom")
    # a derived predicate's atoms follow from the others: they are computed, never stated
    init = frozenset(a for a in spec.init if a.predicate in domain.predicates and a.predicate not in derived)
    for atom in spec.goal + spec.goal_negative:
        if atom.predicate not in domain.predicates:
            raise Mismatch(f"goal atom {atom} of '{spec.name}' uses the predicate '{atom.predicate}', "
                           "which the domain does not declare")
        _check_arity(domain, atom, f"goal atom of '{spec.name}'")
    return Problem(spec.name, domain.name, objects, init, Condition(positive=spec.goal, negative=spec.goal_negative))


def restrict(state: State, predicates: Iterable[str]) -> State:
    """The atoms of ``state`` whose predicate is in ``predicates``."""
    keep = set(predicates)
    return frozenset(a for a in state if a.predicate in keep)


def _check_arity(domain: Domain, atom: Atom, what: str) -> None:
    declared = domain.predicates[atom.predicate].arity
    if declared != len(atom.args):
        raise Mismatch(f"{what} {atom} has {len(atom.args)} argument(s), but the domain declares "
                       f"'{atom.predicate}' with {declared}")


def _typed_objects(domain: Domain, spec: TestProblem, actions: tuple[Step, ...]) -> dict[str, str]:
    objects = {o: t for o, t in spec.objects.items() if o not in domain.constants}
    if not is_typed(domain):
        return {o: ROOT_TYPE for o in objects}
    hints = _type_hints(domain, actions)
    out = {}
    for name, given in objects.items():
        if given is not None:
            if given not in domain.types:
                declared = ", ".join(sorted(domain.types))
                raise Mismatch(f"object '{name}' has the type '{given}', which the domain does not declare "
                               f"(declared types: {declared})")
            out[name] = given
        else:
            out[name] = _most_specific(domain, name, hints.get(name, set()))
    return out


def _type_hints(domain: Domain, actions: tuple[Step, ...]) -> dict[str, set[str]]:
    hints: dict[str, set[str]] = {}
    for step in actions:
        schema = domain.actions.get(step.name)
        if schema is None or schema.arity != len(step.args):
            continue
        for param, arg in zip(schema.parameters, step.args):
            if isinstance(param.type, str):
                hints.setdefault(arg, set()).add(param.type)
    return hints


def _most_specific(domain: Domain, name: str, types: set[str]) -> str:
    """The one type among ``types`` that is a subtype of all the others."""
    for candidate in sorted(types):
        if all(domain.is_subtype(candidate, other) for other in types):
            return candidate
    if not types:
        return ROOT_TYPE
    raise Mismatch(f"the demonstration uses object '{name}' as {', '.join(sorted(types))}, and no one of these "
                   "types is a subtype of the others; give the object a type in the demonstrations")

"""The PDDL requirements a domain's constructs need, computed from the model.

The reader stores these as ``Domain.requirements`` (what a file declares is not trusted:
``:adl``, ``:quantified-preconditions`` and the like are accepted and replaced by the flags
below) and the writer states them, so a domain that is read, written and read again keeps them.

- ``:strips`` always; ``:typing`` for types or typed variables; ``:action-costs`` for
  functions or action costs;
- ``:negative-preconditions`` for a negated atom in any condition, ``:equality`` for ``=``;
- ``:disjunctive-preconditions`` for ``or``, ``imply`` and a negated compound condition,
  ``:existential-preconditions`` for ``exists``, ``:universal-preconditions`` for ``forall``;
- ``:conditional-effects`` for ``when`` and ``forall`` effects (``ConditionalEffect``);
- ``:derived-predicates`` for ``(:derived ...)`` rules.
"""

from __future__ import annotations

from typing import Iterable, Iterator

from sct_sdk.formulas import subformulas
from sct_sdk.model import (
    ROOT_TYPE,
    Atom,
    Condition,
    Domain,
    Equals,
    Exists,
    Forall,
    Imply,
    Not,
    Or,
    Parameter,
)


def conditions(domain: Domain) -> Iterator[Condition]:
    """Every condition of the domain: preconditions, effect conditions, derived-predicate bodies."""
    for action in domain.actions.values():
        yield action.precondition
        for ce in action.conditional:
            yield ce.condition
    for axiom in domain.axioms:
        yield axiom.body


def variables(domain: Domain) -> Iterator[Parameter]:
    """Every typed variable: of predicates, actions, quantifiers, forall effects and derived predicates."""
    for d in domain.predicates.values():
        yield from d.parameters
    for action in domain.actions.values():
        yield from action.parameters
        for ce in action.conditional:
            yield from ce.parameters
    for axiom in domain.axioms:
        yield from axiom.parameters
    for c in conditions(domain):
        for f in c.formulas:
            for sub in subformulas(f):
                if isinstance(sub, (Exists, Forall)):
                    yield from sub.parameters


def _condition_flags(conds: Iterable[Condition]) -> set[str]:
    out: set[str] = set()
    for c in conds:
        if c.negative:
            out.add(":negative-preconditions")
        if c.equal or c.not_equal:
            out.add(":equality")
        for f in c.formulas:
            for sub in subformulas(f):
                if isinstance(sub, Equals):
                    out.add(":equality")
                elif isinstance(sub, Not):
                    out.add(":negative-preconditions" if isinstance(sub.part, Atom) else
                            ":equality" if isinstance(sub.part, Equals) else ":disjunctive-preconditions")
                elif isinstance(sub, (Or, Imply)):
                    out.add(":disjunctive-preconditions")
                elif isinstance(sub, Exists):
                    out.add(":existential-preconditions")
                elif isinstance(sub, Forall):
                    out.add(":universal-preconditions")
    return out


def needed(domain: Domain) -> tuple[str, ...]:
    """The requirements ``domain``'s constructs need, sorted."""
    reqs = {":strips"} | _condition_flags(conditions(domain))
    if len(domain.types) > 1 or any(p.type != ROOT_TYPE for p in variables(domain)):
        reqs.add(":typing")
    if domain.functions or domain.has_action_costs:
        reqs.add(":action-costs")
    if any(a.conditional for a in domain.actions.values()):
        reqs.add(":conditional-effects")
    if domain.axioms:
        reqs.add(":derived-predicates")
    return tuple(sorted(reqs))


__all__ = ["conditions", "needed", "variables"]

"""What perception reads and what it is told: a domain's perceivable predicates (those actions
change) and the task's known facts (the atoms of every other predicate: types, fixed relations)."""

from __future__ import annotations

from sct_sdk.model import Atom, Domain, State, Task


def perceivable_predicates(domain: Domain) -> tuple[str, ...]:
    """The predicates some action adds or deletes (conditionally or not), in the domain's order;
    derived predicates (ADL) are not perceived: they follow from the others."""
    changed = {atom.predicate for schema in domain.actions.values() for atom in (*schema.add, *schema.delete)}
    changed.update(atom.predicate for schema in domain.actions.values() for effect in schema.conditional
                   for atom in (*effect.add, *effect.delete))
    return tuple(name for name in domain.predicates if name in changed)


def known_facts(task: Task) -> State:
    """The initial atoms no action can change: given to perception, never perceived."""
    perceivable = set(perceivable_predicates(task.domain))
    return frozenset(atom for atom in task.problem.init if atom.predicate not in perceivable)


def vocabulary_error(atom: Atom, task: Task) -> str | None:
    """Why ``atom`` cannot be a perceived fact of ``task`` (``None`` when it can)."""
    perceivable = perceivable_predicates(task.domain)
    if atom.predicate not in perceivable:
        return f"{atom}: '{atom.predicate}' is not a predicate to perceive (those are {', '.join(perceivable)})"
    return task.atom_error(atom)

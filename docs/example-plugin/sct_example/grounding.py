"""Ground the action schemas of a task: every binding of parameters to objects that can apply."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

from sct_sdk.model import ActionSchema, Atom, Condition, State, Step, Task, is_variable


@dataclass(frozen=True)
class GroundAction:
    """One ground action with its fluent preconditions and effects (static facts already checked)."""

    step: Step
    pre_pos: frozenset[Atom]
    pre_neg: frozenset[Atom]
    add: frozenset[Atom]
    delete: frozenset[Atom]
    cost: float

    def applicable(self, state: State) -> bool:
        return self.pre_pos <= state and self.pre_neg.isdisjoint(state)

    def apply(self, state: State) -> State:
        """The successor state: deletes first, then adds (PDDL semantics)."""
        return (state - self.delete) | self.add


def holds(condition: Condition, state: State) -> bool:
    """Whether a ground condition holds in ``state``."""
    return (
        all(a in state for a in condition.positive)
        and not any(a in state for a in condition.negative)
        and all(x == y for x, y in condition.equal)
        and all(x != y for x, y in condition.not_equal)
    )


def fluent_predicates(task: Task) -> set[str]:
    """Predicates that some action adds or deletes; the others never change."""
    return {a.predicate for s in task.domain.actions.values() for a in (*s.add, *s.delete)}


def ground_actions(task: Task) -> list[GroundAction]:
    """All ground actions whose static preconditions and (in)equalities hold initially."""
    fluents = fluent_predicates(task)
    out: list[GroundAction] = []
    for schema in task.domain.actions.values():
        for binding in _bindings(task, schema, fluents):
            out.append(_instantiate(task, schema, binding, fluents))
    return out


def _bindings(task: Task, schema: ActionSchema, fluents: set[str]) -> Iterator[dict[str, str]]:
    """Bindings of the schema's parameters, pruned as soon as a static literal fails."""
    pre = schema.precondition
    static_pos = [a for a in pre.positive if a.predicate not in fluents]
    static_neg = [a for a in pre.negative if a.predicate not in fluents]
    candidates = [
        [o for o, t in task.objects.items() if task.domain.is_subtype(t, p.type)] for p in schema.parameters
    ]
    init = task.problem.init

    def consistent(binding: dict[str, str]) -> bool:
        def bound(*terms: str) -> bool:
            return all(not is_variable(t) or t in binding for t in terms)

        def value(term: str) -> str:
            return binding.get(term, term)

        return (
            all(a.substitute(binding) in init for a in static_pos if bound(*a.args))
            and all(a.substitute(binding) not in init for a in static_neg if bound(*a.args))
            and all(value(x) == value(y) for x, y in pre.equal if bound(x, y))
            and all(value(x) != value(y) for x, y in pre.not_equal if bound(x, y))
        )

    def extend(i: int, binding: dict[str, str]) -> Iterator[dict[str, str]]:
        if i == len(schema.parameters):
            yield dict(binding)
            return
        name = schema.parameters[i].name
        for obj in candidates[i]:
            binding[name] = obj
            if consistent(binding):
                yield from extend(i + 1, binding)
            del binding[name]

    yield from extend(0, {})


def _instantiate(task: Task, schema: ActionSchema, binding: dict[str, str], fluents: set[str]) -> GroundAction:
    def ground(atoms: tuple[Atom, ...]) -> frozenset[Atom]:
        """The fluent atoms, bound (every effect atom is fluent by definition)."""
        return frozenset(a.substitute(binding) for a in atoms if a.predicate in fluents)

    pre = schema.precondition
    step = Step(schema.name, tuple(binding[p.name] for p in schema.parameters))
    return GroundAction(
        step,
        ground(pre.positive),
        ground(pre.negative),
        ground(schema.add),
        ground(schema.delete),
        _cost(task, schema, binding),
    )


def _cost(task: Task, schema: ActionSchema, binding: dict[str, str]) -> float:
    """The action's cost: 1 without action costs, else the constant or the ground function value."""
    if schema.cost is None:
        return 1.0
    if isinstance(schema.cost, Atom):
        term = schema.cost.substitute(binding)
        if term not in task.problem.function_values:
            raise ValueError(f"action {schema.name}: cost {term} has no value in the problem's :init")
        return task.problem.function_values[term]
    return float(schema.cost)

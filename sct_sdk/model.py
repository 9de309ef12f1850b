"""The plain data model shared by every stage: domains, problems, atoms, plans.

Everything here is immutable, hashable and free of heavy imports.  Terms are plain
strings: a term that starts with ``?`` is a variable, anything else names an object
or a constant.  Type names are lower-case strings; the root type is ``object``.
A parameter type may be a tuple of names, meaning ``(either t1 t2 ...)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Mapping, Union

ROOT_TYPE = "object"

TypeRef = Union[str, tuple[str, ...]]


def is_variable(term: str) -> bool:
    """True when ``term`` is a variable (``?x``)."""
    return term.startswith("?")


@dataclass(frozen=True, slots=True, order=True)
class Atom:
    """A predicate applied to terms, e.g. ``(on a b)`` or, in a schema, ``(on ?x ?y)``."""

    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"

    def substitute(self, binding: Mapping[str, str]) -> "Atom":
        """Replace variables by the objects ``binding`` maps them to."""
        return Atom(self.predicate, tuple(binding.get(a, a) for a in self.args))


@dataclass(frozen=True, slots=True)
class Parameter:
    """A typed variable of a predicate, function or action schema."""

    name: str
    type: TypeRef = ROOT_TYPE


@dataclass(frozen=True, slots=True)
class PredicateDef:
    """A predicate (or numeric function) declaration."""

    name: str
    parameters: tuple[Parameter, ...] = ()

    @property
    def arity(self) -> int:
        return len(self.parameters)


@dataclass(frozen=True, slots=True)
class Condition:
    """A conjunction of literals: positive and negative atoms, (in)equalities of terms."""

    positive: tuple[Atom, ...] = ()
    negative: tuple[Atom, ...] = ()
    equal: tuple[tuple[str, str], ...] = ()
    not_equal: tuple[tuple[str, str], ...] = ()

    def __bool__(self) -> bool:
        return bool(self.positive or self.negative or self.equal or self.not_equal)

    def literals(self) -> list[str]:
        """The literals in PDDL syntax, positives first."""
        out = [str(a) for a in self.positive]
        out += [f"(not {a})" for a in self.negative]
        out += [f"(= {x} {y})" for x, y in self.equal]
        out += [f"(not (= {x} {y}))" for x, y in self.not_equal]
        return out


#: An action's cost: a constant, or a numeric function term such as ``(road-length ?a ?b)``.
CostExpr = Union[float, Atom]


@dataclass(frozen=True, slots=True)
class ActionSchema:
    """A lifted STRIPS action with typed parameters."""

    name: str
    parameters: tuple[Parameter, ...]
    precondition: Condition = Condition()
    add: tuple[Atom, ...] = ()
    delete: tuple[Atom, ...] = ()
    #: ``None`` when the domain has no action costs (every action then costs 1).
    cost: CostExpr | None = None

    @property
    def arity(self) -> int:
        return len(self.parameters)


@dataclass(frozen=True)
class Domain:
    """A planning domain: types, constants, predicates, functions and action schemas."""

    name: str
    requirements: tuple[str, ...] = ()
    #: type name -> parent type name (``object`` maps to ``None``).
    types: Mapping[str, str | None] = field(default_factory=lambda: {ROOT_TYPE: None})
    #: constant name -> type name.
    constants: Mapping[str, str] = field(default_factory=dict)
    predicates: Mapping[str, PredicateDef] = field(default_factory=dict)
    functions: Mapping[str, PredicateDef] = field(default_factory=dict)
    actions: Mapping[str, ActionSchema] = field(default_factory=dict)

    def ancestors(self, type_name: str) -> tuple[str, ...]:
        """``type_name`` followed by its supertypes up to ``object``."""
        chain = []
        current: str | None = type_name
        while current is not None and current not in chain:
            chain.append(current)
            current = self.types.get(current, ROOT_TYPE if current != ROOT_TYPE else None)
        return tuple(chain)

    def is_subtype(self, type_name: str, of: TypeRef) -> bool:
        """True when an object of ``type_name`` may stand where ``of`` is expected."""
        wanted = (of,) if isinstance(of, str) else of
        return any(t in wanted for t in self.ancestors(type_name))

    @property
    def has_action_costs(self) -> bool:
        return any(a.cost is not None for a in self.actions.values())


@dataclass(frozen=True)
class Problem:
    """A planning problem over a domain: objects, initial state and goal."""

    name: str
    domain_name: str
    #: object name -> type name (domain constants are not repeated here).
    objects: Mapping[str, str] = field(default_factory=dict)
    init: frozenset[Atom] = frozenset()
    goal: Condition = Condition()
    #: ground numeric function values from ``(= (f a b) 3)`` in ``:init``.
    function_values: Mapping[Atom, float] = field(default_factory=dict)
    #: ``"minimize"`` or ``"maximize"`` with its expression, e.g. ``("minimize", "(total-cost)")``.
    metric: tuple[str, str] | None = None


@dataclass(frozen=True, slots=True)
class Step:
    """One ground action of a plan: a name and its object arguments."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"

    def as_list(self) -> list[str]:
        """The paper's list form, ``[name, arg, ...]``."""
        return [self.name, *self.args]


@dataclass(frozen=True)
class Plan:
    """A sequence of ground actions."""

    steps: tuple[Step, ...] = ()

    @classmethod
    def of(cls, steps: Iterable[Step | tuple | list]) -> "Plan":
        """Build a plan from steps or from ``(name, arg, ...)`` sequences."""
        out = []
        for s in steps:
            if isinstance(s, Step):
                out.append(s)
            else:
                name, *args = s
                out.append(Step(str(name), tuple(str(a) for a in args)))
        return cls(tuple(out))

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self):
        return iter(self.steps)

    def __getitem__(self, index: int) -> Step:
        return self.steps[index]


State = frozenset[Atom]


@dataclass(frozen=True)
class Task:
    """A domain together with one of its problems: what planners and validators consume."""

    domain: Domain
    problem: Problem

    @property
    def objects(self) -> dict[str, str]:
        """Every object and constant with its type."""
        return {**self.domain.constants, **self.problem.objects}

    def atom_error(self, atom: Atom) -> str | None:
        """Why ``atom`` cannot be a fact of this task (an unknown predicate, the wrong number of
        arguments, an unknown object); ``None`` when it can."""
        predicate = self.domain.predicates.get(atom.predicate)
        if predicate is None:
            return f"unknown predicate '{atom.predicate}' (the domain has {', '.join(sorted(self.domain.predicates))})"
        if predicate.arity != len(atom.args):
            return f"{atom} has {len(atom.args)} argument(s); '{atom.predicate}' takes {predicate.arity}"
        unknown = [a for a in atom.args if a not in self.objects]
        return f"{atom} names the unknown object '{unknown[0]}'" if unknown else None

"""The plain data model shared by every stage: domains, problems, atoms, plans.

Everything here is immutable, hashable and free of heavy imports.  Terms are plain
strings: a term that starts with ``?`` is a variable, anything else names an object
or a constant.  Type names are lower-case strings; the root type is ``object``.
A parameter type may be a tuple of names, meaning ``(either t1 t2 ...)``.

Beyond STRIPS (ADL): a :class:`Condition` keeps its literal conjuncts in ``positive`` /
``negative`` / ``equal`` / ``not_equal`` and every other conjunct (``or``, ``imply``,
``exists``, ``forall``, a negated compound) as a :data:`Formula` in ``formulas``; an action's
``(forall ... (when ...))`` effects are :class:`ConditionalEffect` s beside its plain
``add``/``delete``; ``(:derived ...)`` rules are the domain's :class:`Axiom` s.  A STRIPS
consumer that meets anything of this refuses it by asking :attr:`Domain.adl_features`.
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


# --- formulas (ADL) ------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Equals:
    """``(= x y)`` between two terms."""

    left: str
    right: str

    def __str__(self) -> str:
        return f"(= {self.left} {self.right})"


@dataclass(frozen=True, slots=True)
class Not:
    """``(not f)``."""

    part: "Formula"

    def __str__(self) -> str:
        return f"(not {self.part})"


@dataclass(frozen=True, slots=True)
class And:
    """``(and f ...)``; the empty conjunction is true."""

    parts: tuple["Formula", ...] = ()

    def __str__(self) -> str:
        return "(and " + " ".join(map(str, self.parts)) + ")" if self.parts else "(and)"


@dataclass(frozen=True, slots=True)
class Or:
    """``(or f ...)``; the empty disjunction is false."""

    parts: tuple["Formula", ...] = ()

    def __str__(self) -> str:
        return "(or " + " ".join(map(str, self.parts)) + ")" if self.parts else "(or)"


@dataclass(frozen=True, slots=True)
class Imply:
    """``(imply a b)``."""

    condition: "Formula"
    then: "Formula"

    def __str__(self) -> str:
        return f"(imply {self.condition} {self.then})"


def _typed_text(parameters: tuple["Parameter", ...]) -> str:
    out = []
    for p in parameters:
        t = p.type if isinstance(p.type, str) else "(either " + " ".join(p.type) + ")"
        out.append(p.name if t == ROOT_TYPE else f"{p.name} - {t}")
    return " ".join(out)


@dataclass(frozen=True, slots=True)
class Exists:
    """``(exists (?v - t ...) f)``: ``body`` holds for some objects of the variables' types."""

    parameters: tuple["Parameter", ...]
    body: "Formula"

    def __str__(self) -> str:
        return f"(exists ({_typed_text(self.parameters)}) {self.body})"


@dataclass(frozen=True, slots=True)
class Forall:
    """``(forall (?v - t ...) f)``: ``body`` holds for all objects of the variables' types."""

    parameters: tuple["Parameter", ...]
    body: "Formula"

    def __str__(self) -> str:
        return f"(forall ({_typed_text(self.parameters)}) {self.body})"


#: A first-order formula over atoms and term equalities.
Formula = Union[Atom, Equals, Not, And, Or, Imply, Exists, Forall]


@dataclass(frozen=True, slots=True)
class Condition:
    """A conjunction: literals (positive and negative atoms, (in)equalities of terms) and, for
    ADL, further conjuncts that are not literals (``formulas``)."""

    positive: tuple[Atom, ...] = ()
    negative: tuple[Atom, ...] = ()
    equal: tuple[tuple[str, str], ...] = ()
    not_equal: tuple[tuple[str, str], ...] = ()
    #: conjuncts that are not literals: ``or``, ``imply``, ``exists``, ``forall``, negated compounds.
    formulas: tuple[Formula, ...] = ()

    def __bool__(self) -> bool:
        return bool(self.positive or self.negative or self.equal or self.not_equal or self.formulas)

    def literals(self) -> list[str]:
        """The conjuncts in PDDL syntax: positives first, then negatives, (in)equalities and formulas."""
        out = [str(a) for a in self.positive]
        out += [f"(not {a})" for a in self.negative]
        out += [f"(= {x} {y})" for x, y in self.equal]
        out += [f"(not (= {x} {y}))" for x, y in self.not_equal]
        out += [str(f) for f in self.formulas]
        return out

    def conjuncts(self) -> list[Formula]:
        """Every conjunct as a formula, in the order of :meth:`literals`."""
        out: list[Formula] = list(self.positive)
        out += [Not(a) for a in self.negative]
        out += [Equals(x, y) for x, y in self.equal]
        out += [Not(Equals(x, y)) for x, y in self.not_equal]
        out += list(self.formulas)
        return out

    def formula(self) -> Formula:
        """The whole condition as one formula (a single conjunct stands alone)."""
        parts = self.conjuncts()
        return parts[0] if len(parts) == 1 else And(tuple(parts))


@dataclass(frozen=True, slots=True)
class ConditionalEffect:
    """``(forall (?v ...) (when <condition> <effect>))``: for every binding of ``parameters``
    (over their types) under which ``condition`` holds in the state before the step, delete
    ``delete`` and add ``add`` (with the action's parameters bound as well)."""

    parameters: tuple["Parameter", ...] = ()
    condition: Condition = Condition()
    add: tuple[Atom, ...] = ()
    delete: tuple[Atom, ...] = ()

    def __str__(self) -> str:
        literals = [str(a) for a in self.add] + [f"(not {a})" for a in self.delete]
        body = literals[0] if len(literals) == 1 else "(and " + " ".join(literals) + ")"
        if self.condition:
            conds = self.condition.literals()
            body = f"(when {conds[0] if len(conds) == 1 else '(and ' + ' '.join(conds) + ')'} {body})"
        return f"(forall ({_typed_text(self.parameters)}) {body})" if self.parameters else body


@dataclass(frozen=True, slots=True)
class Axiom:
    """A derived-predicate rule ``(:derived (p ?x ...) <body>)``: ``head`` holds in a state
    where ``body`` holds for the head's variables (typed by ``parameters``)."""

    head: Atom
    parameters: tuple["Parameter", ...]
    body: Condition

    def __str__(self) -> str:
        conds = self.body.literals()
        body = conds[0] if len(conds) == 1 else "(and " + " ".join(conds) + ")"
        return f"(:derived {self.head} {body})"


#: An action's cost: a constant, or a numeric function term such as ``(road-length ?a ?b)``.
CostExpr = Union[float, Atom]


@dataclass(frozen=True, slots=True)
class ActionSchema:
    """A lifted action with typed parameters: STRIPS, or ADL with formulas in its precondition
    (``precondition.formulas``) and conditional or universal effects (``conditional``)."""

    name: str
    parameters: tuple[Parameter, ...]
    precondition: Condition = Condition()
    add: tuple[Atom, ...] = ()
    delete: tuple[Atom, ...] = ()
    #: ``None`` when the domain has no action costs (every action then costs 1).
    cost: CostExpr | None = None
    #: ``forall`` / ``when`` effects, applied beside ``add`` and ``delete``.
    conditional: tuple[ConditionalEffect, ...] = ()

    @property
    def arity(self) -> int:
        return len(self.parameters)

    @property
    def is_strips(self) -> bool:
        """True when the precondition is a conjunction of literals and every effect is plain."""
        return not (self.precondition.formulas or self.conditional)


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
    #: derived-predicate rules; their head predicates are declared in ``predicates`` too.
    axioms: tuple[Axiom, ...] = ()

    @property
    def derived(self) -> frozenset[str]:
        """The derived predicates (heads of axioms): no action may change them."""
        return frozenset(a.head.predicate for a in self.axioms)

    @property
    def adl_features(self) -> tuple[str, ...]:
        """The constructs beyond STRIPS the domain uses, by name (empty for a STRIPS domain)."""
        out = []
        if any(a.precondition.formulas for a in self.actions.values()):
            out.append("formula preconditions")
        if any(a.conditional for a in self.actions.values()):
            out.append("conditional effects")
        if self.axioms:
            out.append("derived predicates")
        return tuple(out)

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

    @property
    def adl_features(self) -> tuple[str, ...]:
        """The domain's :attr:`Domain.adl_features`, and ``formula goal`` for a goal with formulas."""
        extra = ("formula goal",) if self.problem.goal.formulas else ()
        return self.domain.adl_features + extra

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

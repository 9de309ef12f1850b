"""A task compiled for validation: schema templates, object types and a ground-action cache.

Names are normalised to lower case (PDDL is case-insensitive and plans written by language
models are not careful about case).  Every atom is interned, so states are frozensets of
shared ``Atom`` objects and all set operations reuse the hashes stored in the sets.

A STRIPS schema grounds to a :class:`GroundAction` (set operations only).  An ADL schema (formula
preconditions, conditional effects) grounds to an :class:`AdlAction`: the same literal part,
plus its formula conjuncts and conditional effects with the step's arguments substituted
once, evaluated per state by :mod:`sct_sdk.formulas`.
"""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.errors import clip
from sct_sdk.formulas import (
    EMPTY_BINDING, AtomIndex, AxiomProgram, Join, ObjectIndex, ObjectsOf, TypeSets, conjuncts_of, holds, lower, lower_axiom,
    lower_effect, substitute, why_not,
)
from sct_sdk.model import ActionSchema, Atom, Condition, ConditionalEffect, Formula, Parameter, Task, is_variable
from sct_sdk.validators import FailureKind

#: a template term: an index into the step's arguments, or a constant.
Slot = int | str
AtomTemplate = tuple[str, tuple[Slot, ...]]

#: ground actions cached per validator; the cache is emptied when it grows past this size.
CACHE_LIMIT = 200_000


@dataclass(frozen=True, slots=True)
class GroundAction:
    """One applicable-if-preconditions-hold ground action, ready for set operations."""

    pre: frozenset[Atom]
    neg: frozenset[Atom]
    add: frozenset[Atom]
    delete: frozenset[Atom]
    cost: float
    #: ordered literals for diagnostics: positive atoms, negative atoms, failed (in)equalities.
    pre_order: tuple[Atom, ...]
    neg_order: tuple[Atom, ...]
    static_failures: tuple[str, ...]

    def unsatisfied(self, state: frozenset[Atom]) -> tuple[str, ...]:
        """The precondition literals that do not hold in ``state``, in PDDL syntax."""
        out = [str(a) for a in self.pre_order if a not in state]
        out += [f"(not {a})" for a in self.neg_order if a in state]
        return (*out, *self.static_failures)


@dataclass(frozen=True, slots=True)
class GroundEffect:
    """A conditional effect of one step: the step's arguments substituted, its own variables
    left; ``join`` reads the bindings worth trying off the state (see :class:`Join`)."""

    parameters: tuple[Parameter, ...]
    condition: Formula | None
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    join: Join


@dataclass(frozen=True, slots=True)
class AdlAction(GroundAction):
    """A ground ADL action: the literal part of :class:`GroundAction` plus ground formula
    conjuncts (``formulas``) and conditional effects, evaluated against a state."""

    formulas: tuple[Formula, ...] = ()
    effects: tuple[GroundEffect, ...] = ()
    #: the predicates the effects' joins read from a state.
    joined: frozenset[str] = frozenset()

    def applicable(self, state: frozenset[Atom], objects_of: ObjectsOf) -> bool:
        """True when the whole precondition holds in ``state`` (derived atoms included)."""
        if self.static_failures or not self.pre <= state or not state.isdisjoint(self.neg):
            return False
        for f in self.formulas:
            if not holds(f, state, EMPTY_BINDING, objects_of):
                return False
        return True

    def unsatisfied_formulas(self, state: frozenset[Atom], objects_of: ObjectsOf) -> tuple[str, ...]:
        """For each formula conjunct that fails in ``state``, the sub-formula that makes it fail."""
        texts = (why_not(f, state, EMPTY_BINDING, objects_of) for f in self.formulas)
        return tuple(t for t in texts if t is not None)

    def fired(self, state: frozenset[Atom], objects_of: ObjectsOf, sets: TypeSets
              ) -> tuple[frozenset[Atom], frozenset[Atom]]:
        """``(add, delete)`` in ``state`` (the state before the step): plain effects and every
        conditional effect, for each binding of its variables whose condition holds."""
        if not self.effects:
            return self.add, self.delete
        add, delete = set(self.add), set(self.delete)
        index = AtomIndex(state, self.joined)
        for effect in self.effects:
            condition = effect.condition
            for b in effect.join.bindings(index, objects_of, sets):
                if condition is None or holds(condition, state, b, objects_of):
                    add.update(a.substitute(b) for a in effect.add)
                    delete.update(a.substitute(b) for a in effect.delete)
        return frozenset(add), frozenset(delete)


@dataclass(frozen=True, slots=True)
class Rejection:
    """A step that names no applicable ground action whatever the state."""

    kind: FailureKind
    reason: str
    unsatisfied: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class SchemaTemplate:
    """An action schema with every term resolved to an argument index or a constant."""

    name: str
    parameters: tuple[tuple[str, frozenset[str]], ...]  # (variable, accepted type names)
    pre: tuple[AtomTemplate, ...]
    neg: tuple[AtomTemplate, ...]
    equal: tuple[tuple[Slot, Slot], ...]
    not_equal: tuple[tuple[Slot, Slot], ...]
    add: tuple[AtomTemplate, ...]
    delete: tuple[AtomTemplate, ...]
    cost: float | AtomTemplate
    #: ADL: formula conjuncts of the precondition and conditional effects (lower case, lifted).
    formulas: tuple[Formula, ...] = ()
    conditional: tuple[ConditionalEffect, ...] = ()


def _lower_atom(atom: Atom) -> Atom:
    return Atom(atom.predicate.lower(), tuple(a.lower() for a in atom.args))


def _slot(term: str, index: dict[str, int]) -> Slot:
    term = term.lower()
    if is_variable(term):
        return index[term]  # a free variable is a parse error upstream: let it surface
    return term


def _template(atom: Atom, index: dict[str, int]) -> AtomTemplate:
    return atom.predicate.lower(), tuple(_slot(t, index) for t in atom.args)


def _compile_schema(schema: ActionSchema, unit_cost: float) -> SchemaTemplate:
    index = {p.name.lower(): i for i, p in enumerate(schema.parameters)}
    pre: Condition = schema.precondition
    cost = schema.cost
    return SchemaTemplate(
        name=schema.name.lower(),
        parameters=tuple(
            (p.name.lower(), frozenset(t.lower() for t in ((p.type,) if isinstance(p.type, str) else p.type)))
            for p in schema.parameters
        ),
        pre=tuple(_template(a, index) for a in pre.positive),
        neg=tuple(_template(a, index) for a in pre.negative),
        equal=tuple((_slot(x, index), _slot(y, index)) for x, y in pre.equal),
        not_equal=tuple((_slot(x, index), _slot(y, index)) for x, y in pre.not_equal),
        add=tuple(_template(a, index) for a in schema.add),
        delete=tuple(_template(a, index) for a in schema.delete),
        cost=unit_cost if cost is None else (float(cost) if not isinstance(cost, Atom) else _template(cost, index)),
        formulas=tuple(lower(f) for f in pre.formulas),
        conditional=tuple(lower_effect(e) for e in schema.conditional),
    )


def _ground_effect(effect: ConditionalEffect, binding: dict[str, str]) -> GroundEffect:
    own = {p.name for p in effect.parameters}
    outer = {k: v for k, v in binding.items() if k not in own}
    condition = substitute(effect.condition.formula(), outer) if effect.condition else None
    return GroundEffect(
        effect.parameters,
        condition,
        tuple(a.substitute(outer) for a in effect.add),
        tuple(a.substitute(outer) for a in effect.delete),
        Join(effect.parameters, conjuncts_of(condition)),
    )


def _bind(slot: Slot, args: tuple[str, ...]) -> str:
    return args[slot] if isinstance(slot, int) else slot


class CompiledTask:
    """A task's actions, objects and initial state in the form the simulator needs."""

    def __init__(self, task: Task):
        domain, problem = task.domain, task.problem
        self._atoms: dict[tuple[str, tuple[str, ...]], Atom] = {}
        unit_cost = 0.0 if domain.has_action_costs else 1.0  # PDDL: no cost effect -> cost 0
        self.schemas = {s.name.lower(): _compile_schema(s, unit_cost) for s in domain.actions.values()}
        self.object_types: dict[str, frozenset[str]] = {
            name.lower(): frozenset(t.lower() for t in domain.ancestors(type_name))
            for name, type_name in task.objects.items()
        }
        self.function_values = {self.intern(_lower_atom(a)): v for a, v in problem.function_values.items()}
        self.init: frozenset[Atom] = frozenset(self.intern(_lower_atom(a)) for a in problem.init)
        goal = problem.goal
        self.goal = Condition(
            tuple(self.intern(_lower_atom(a)) for a in goal.positive),
            tuple(self.intern(_lower_atom(a)) for a in goal.negative),
            tuple((x.lower(), y.lower()) for x, y in goal.equal),
            tuple((x.lower(), y.lower()) for x, y in goal.not_equal),
            tuple(lower(f) for f in goal.formulas),
        )
        #: True when the task needs the formula path (ADL schemas, axioms, a goal with formulas).
        self.adl = bool(domain.axioms or goal.formulas or any(s.formulas or s.conditional for s in self.schemas.values()))
        #: objects of each type (lower case), for quantifiers; ``None`` for a STRIPS task.
        self.objects_of: ObjectIndex | None = ObjectIndex.of(task, lower=True) if self.adl else None
        #: the same as sets, for checking the type of an object a join reads off a state.
        self.type_sets = TypeSets(self.objects_of) if self.adl else None
        #: the domain's axioms, stratified (``None`` without axioms); ``derive(state)`` closes a state.
        self.axioms = AxiomProgram(tuple(lower_axiom(a) for a in domain.axioms)) if domain.axioms else None
        #: (step name, step args) as written -> its ground action or rejection; see ``ground``.
        self.cache: dict[tuple[str, tuple[str, ...]], GroundAction | Rejection] = {}

    def derive(self, state: frozenset[Atom]) -> frozenset[Atom]:
        """``state`` with its derived atoms (``state`` itself without axioms)."""
        return state if self.axioms is None else self.axioms(state, self.objects_of)

    def intern(self, atom: Atom) -> Atom:
        """The shared instance of ``atom``."""
        return self._atoms.setdefault((atom.predicate, atom.args), atom)

    def ground(self, name: str, args: tuple[str, ...]) -> GroundAction | Rejection:
        """The ground action a step names (cached), or why it names none."""
        key = (name, args)
        found = self.cache.get(key)
        if found is None:
            if len(self.cache) >= CACHE_LIMIT:
                self.cache.clear()
            found = self.cache[key] = self._instantiate(name.lower(), tuple(a.lower() for a in args))
        return found

    def _atom(self, template: AtomTemplate, args: tuple[str, ...]) -> Atom:
        predicate, slots = template
        ground_args = tuple(_bind(s, args) for s in slots)
        atom = self._atoms.get((predicate, ground_args))
        if atom is None:
            atom = self._atoms[(predicate, ground_args)] = Atom(predicate, ground_args)
        return atom

    def _instantiate(self, name: str, args: tuple[str, ...]) -> GroundAction | Rejection:
        schema = self.schemas.get(name)
        if schema is None:
            return Rejection(FailureKind.UNKNOWN_ACTION, f"unknown action '{clip(name)}'{self._suggestion(name)}")
        if len(args) != len(schema.parameters):
            signature = " ".join(v for v, _ in schema.parameters)
            return Rejection(
                FailureKind.WRONG_ARITY,
                f"action '{name}' takes {len(schema.parameters)} argument(s) ({name} {signature}), got {len(args)}",
            )
        for position, (arg, (variable, accepted)) in enumerate(zip(args, schema.parameters), start=1):
            types = self.object_types.get(arg)
            if types is None:
                return Rejection(FailureKind.UNKNOWN_OBJECT, f"argument {position} of '{name}': unknown object '{clip(arg)}'")
            if types.isdisjoint(accepted):
                expected = " or ".join(sorted(accepted))
                return Rejection(
                    FailureKind.TYPE_MISMATCH,
                    f"argument {position} of '{name}' ({variable}) must be of type {expected}, "
                    f"but '{arg}' is not",
                )
        static_failures = tuple(
            f"(= {_bind(x, args)} {_bind(y, args)})" for x, y in schema.equal if _bind(x, args) != _bind(y, args)
        ) + tuple(
            f"(not (= {_bind(x, args)} {_bind(y, args)}))"
            for x, y in schema.not_equal
            if _bind(x, args) == _bind(y, args)
        )
        cost = schema.cost
        if not isinstance(cost, float):
            term = self._atom(cost, args)
            if term not in self.function_values:
                return Rejection(FailureKind.UNDEFINED_VALUE, f"the cost {term} of '{name}' has no value in the problem")
            cost = self.function_values[term]
        pre_order = tuple(dict.fromkeys(self._atom(t, args) for t in schema.pre))
        neg_order = tuple(dict.fromkeys(self._atom(t, args) for t in schema.neg))
        fields = {
            "pre": frozenset(pre_order),
            "neg": frozenset(neg_order),
            "add": frozenset(self._atom(t, args) for t in schema.add),
            "delete": frozenset(self._atom(t, args) for t in schema.delete),
            "cost": cost,
            "pre_order": pre_order,
            "neg_order": neg_order,
            "static_failures": static_failures,
        }
        if not (schema.formulas or schema.conditional):
            return GroundAction(**fields)
        binding = {variable: arg for (variable, _), arg in zip(schema.parameters, args)}
        effects = tuple(_ground_effect(e, binding) for e in schema.conditional)
        return AdlAction(
            **fields,
            formulas=tuple(substitute(f, binding) for f in schema.formulas),
            effects=effects,
            joined=frozenset().union(*(e.join.predicates for e in effects)),
        )

    def _suggestion(self, name: str) -> str:
        import difflib

        close = difflib.get_close_matches(name, self.schemas, n=1)
        return f" (did you mean '{close[0]}'?)" if close else ""

"""Lifted evaluation of ADL formulas, derived predicates and effects over a state.

A state is a set of ground :class:`~sct_sdk.model.Atom` s (closed world: an atom not in it is
false).  A formula is evaluated under a ``binding`` (variable -> object) for its free variables;
a quantifier ranges over the objects of its variables' types, which ``objects_of`` lists
(``objects_of(type_ref) -> objects``; :class:`ObjectIndex` builds one for a task).

- :func:`holds` evaluates a formula; :func:`why_not` names the innermost sub-formula that makes
  it false, in PDDL text with the variables substituted (the validator's step diagnostics);
- :func:`derive` closes a state under the domain's ``:derived`` rules (stratified negation:
  each stratum is a least fixpoint; a derived predicate that depends on its own negation is an
  error);
- :func:`fired` gives the atoms an action deletes and adds in a state: the plain effects and
  every conditional effect whose condition holds in the state *before* the step, for every
  binding of its ``forall`` variables.  The successor is ``(state - delete) | add`` (PDDL's and
  VAL's semantics: an atom both deleted and added stays true).

For speed over many states, :class:`AxiomProgram` (what :func:`derive` runs) stratifies once
and evaluates each stratum semi-naively, and a :class:`Join` reads the bindings worth trying
for a conjunction off a state's :class:`AtomIndex` instead of enumerating every object (the
validator's conditional effects use it too).

Names are compared exactly: callers that want PDDL's case-insensitivity lower-case formulas
(:func:`lower`), states and objects alike, as the validator does.  Pure Python, no heavy imports.
"""

from __future__ import annotations

from collections.abc import Callable, Container, Iterable, Iterator, Mapping, Sequence
from functools import lru_cache
from itertools import product

from .errors import SctError, clip
from .model import (
    ActionSchema, And, Atom, Axiom, Condition, ConditionalEffect, Domain, Equals, Exists, Forall, Formula, Imply, Not,
    Or, Parameter, Task, TypeRef,
)

#: ``objects_of(type_ref)``: the objects (constants included) of a type or an ``(either ...)`` tuple.
ObjectsOf = Callable[[TypeRef], Sequence[str]]
#: variable -> object.
Binding = Mapping[str, str]

#: the longest diagnostic :func:`why_not` returns (longer ones are clipped).
WHY_LIMIT = 240

_EMPTY: dict[str, str] = {}
#: the empty binding (for ground formulas); never mutated.
EMPTY_BINDING: Binding = _EMPTY


# --- objects by type ---------------------------------------------------------------------------
class ObjectIndex:
    """``objects_of`` for a task: the objects and constants of each type (subtypes included), in
    declaration order; ``lower=True`` lower-cases object and type names (the validator's view)."""

    def __init__(self, objects: Mapping[str, str], domain: Domain, lower: bool = False):
        by_type: dict[str, dict[str, None]] = {}
        for name, type_name in objects.items():
            for t in domain.ancestors(type_name):
                by_type.setdefault(t.lower() if lower else t, {})[name.lower() if lower else name] = None
        self._by_type: dict[TypeRef, tuple[str, ...]] = {t: tuple(names) for t, names in by_type.items()}
        self.lower = lower

    @classmethod
    def of(cls, task: Task, lower: bool = False) -> ObjectIndex:
        return cls(task.objects, task.domain, lower)

    def __call__(self, type_ref: TypeRef) -> tuple[str, ...]:
        found = self._by_type.get(type_ref)
        if found is None:
            if isinstance(type_ref, str):
                return ()
            found = self._by_type[type_ref] = tuple(dict.fromkeys(o for t in type_ref for o in self(t)))
        return found


def _no_objects(type_ref: TypeRef) -> Sequence[str]:
    raise SctError("a quantified formula needs the task's objects (pass objects_of, e.g. ObjectIndex.of(task))")


def bindings(parameters: Sequence[Parameter], binding: Binding, objects_of: ObjectsOf | None) -> Iterator[dict[str, str]]:
    """``binding`` extended by every assignment of ``parameters`` to objects of their types.

    The same dictionary is yielded each time, updated: copy it to keep one."""
    current = dict(binding)
    if not parameters:
        yield current
        return
    objects_of = objects_of or _no_objects
    if len(parameters) == 1:
        name = parameters[0].name
        for value in objects_of(parameters[0].type):
            current[name] = value
            yield current
        return
    names = [p.name for p in parameters]
    for values in product(*(objects_of(p.type) for p in parameters)):
        current.update(zip(names, values))
        yield current


class TypeSets:
    """``objects_of`` as sets, cached per type: is an object of a type?"""

    def __init__(self, objects_of: ObjectsOf | None):
        self.objects_of = objects_of or _no_objects
        self._sets: dict[TypeRef, frozenset[str]] = {}

    def __call__(self, type_ref: TypeRef) -> frozenset[str]:
        found = self._sets.get(type_ref)
        if found is None:
            found = self._sets[type_ref] = frozenset(self.objects_of(type_ref))
        return found


class AtomIndex:
    """The atoms of a state by predicate, and by the values at some argument positions (tables
    made on first use); :meth:`add` keeps them up to date as a fixpoint grows the state."""

    def __init__(self, atoms: Iterable[Atom], predicates: Container[str] | None = None):
        by_predicate: dict[str, list[Atom]] = {}
        for atom in atoms:
            if predicates is None or atom.predicate in predicates:
                by_predicate.setdefault(atom.predicate, []).append(atom)
        self._by_predicate = by_predicate
        self._keyed: dict[tuple[str, tuple[int, ...]], dict[tuple[str, ...], list[Atom]]] = {}

    def matching(self, predicate: str, positions: tuple[int, ...], values: tuple[str, ...]) -> Sequence[Atom]:
        """The atoms of ``predicate`` with ``values`` at ``positions`` (all of them for none)."""
        if not positions:
            return self._by_predicate.get(predicate, ())
        table = self._keyed.get((predicate, positions))
        if table is None:
            table = self._keyed[(predicate, positions)] = {}
            last = max(positions)
            for atom in self._by_predicate.get(predicate, ()):
                if len(atom.args) > last:
                    table.setdefault(tuple([atom.args[i] for i in positions]), []).append(atom)
        return table.get(values, ())

    def add(self, atom: Atom) -> None:
        self._by_predicate.setdefault(atom.predicate, []).append(atom)
        for (predicate, positions), table in self._keyed.items():
            if predicate == atom.predicate and len(atom.args) > max(positions):
                table.setdefault(tuple([atom.args[i] for i in positions]), []).append(atom)


class Join:
    """The bindings of ``parameters`` worth trying for a conjunction of ``conjuncts``: a join
    of its positive atoms over a state's :class:`AtomIndex`.

    The conjunction can only hold where its positive atoms are in the state, so the variables
    they mention are read off the state's atoms, one atom after the other (each looked up by
    the values already bound), and checked against their types; the other parameters range
    over their types.  The bindings are candidates: the caller still evaluates the conjuncts.
    ``first`` forces the atom the join starts from (semi-naive evaluation feeds it new atoms)."""

    __slots__ = ("parameters", "predicates", "rest", "steps")

    def __init__(self, parameters: Sequence[Parameter], conjuncts: Sequence[Formula], first: Atom | None = None):
        types = {p.name: p.type for p in parameters}
        atoms = [c for c in conjuncts if c.__class__ is Atom and types.keys() & set(c.args)]
        bound: set[str] = set()
        #: (predicate, arity, key positions, key terms, [(position, variable, type)] to bind)
        self.steps: list[tuple[str, int, tuple[int, ...], tuple[str, ...], tuple[tuple[int, str, TypeRef], ...]]] = []
        while atoms:
            if first is not None and not self.steps:
                atom = first
                atoms.remove(first)
            else:  # the most selective next: most positions known, then most variables to bind
                atom = max(atoms, key=lambda a: (sum(t in bound or t not in types for t in a.args),
                                                 len(set(a.args) & types.keys())))
                atoms.remove(atom)
                if all(t in bound for t in atom.args if t in types):
                    continue  # nothing left to bind: the caller's check covers it
            key = tuple(i for i, t in enumerate(atom.args) if t in bound or t not in types)
            new = tuple((i, t, types[t]) for i, t in enumerate(atom.args) if t in types and t not in bound)
            self.steps.append((atom.predicate, len(atom.args), key, tuple(atom.args[i] for i in key), new))
            bound.update(t for _, t, _ in new)
        self.parameters = tuple(parameters)
        self.rest = tuple(p for p in parameters if p.name not in bound)
        self.predicates = frozenset(step[0] for step in self.steps)

    def bindings(self, index: AtomIndex, objects_of: ObjectsOf | None, sets: TypeSets,
                 first: Sequence[Atom] | None = None) -> Iterator[dict[str, str]]:
        """Candidate bindings; with ``first``, only those whose first join atom is one of these
        atoms.  A yielded dictionary may be reused: copy it to keep one."""
        if not self.steps:
            yield from bindings(self.parameters, _EMPTY, objects_of)
            return
        yield from self._join(0, {}, index, objects_of, sets, first)

    def _join(self, k: int, b: dict[str, str], index: AtomIndex, objects_of: ObjectsOf | None, sets: TypeSets,
              first: Sequence[Atom] | None) -> Iterator[dict[str, str]]:
        if k == len(self.steps):
            if self.rest:
                yield from bindings(self.rest, b, objects_of)
            else:
                yield b
            return
        predicate, arity, key, terms, new = self.steps[k]
        values = tuple([b.get(t, t) for t in terms])
        if k == 0 and first is not None:
            candidates = [a for a in first if a.predicate == predicate
                          and len(a.args) == arity and all(a.args[i] == v for i, v in zip(key, values))]
        else:
            candidates = index.matching(predicate, key, values)
        for atom in candidates:
            args = atom.args
            if len(args) != arity:
                continue
            extended = dict(b)
            for i, variable, type_ref in new:
                value = args[i]
                previous = extended.get(variable)
                if previous is None:
                    if value not in sets(type_ref):
                        break
                    extended[variable] = value
                elif previous != value:
                    break
            else:
                yield from self._join(k + 1, extended, index, objects_of, sets, None)


def conjuncts_of(f: Formula | None) -> tuple[Formula, ...]:
    """The top-level conjuncts of ``f`` (nested ``and`` s flattened)."""
    if f is None:
        return ()
    if f.__class__ is not And:
        return (f,)
    return tuple(c for part in f.parts for c in conjuncts_of(part))


def subformulas(f: Formula) -> Iterator[Formula]:
    """``f`` and every formula inside it, outermost first."""
    yield f
    cls = f.__class__
    if cls is Not:
        yield from subformulas(f.part)
    elif cls is And or cls is Or:
        for part in f.parts:
            yield from subformulas(part)
    elif cls is Imply:
        yield from subformulas(f.condition)
        yield from subformulas(f.then)
    elif cls is Exists or cls is Forall:
        yield from subformulas(f.body)


# --- rewriting ---------------------------------------------------------------------------------
def substitute(f: Formula, binding: Binding) -> Formula:
    """``f`` with its free variables replaced as ``binding`` says (quantified ones are kept)."""
    if not binding:
        return f
    cls = f.__class__
    if cls is Atom:
        return Atom(f.predicate, tuple([binding.get(a, a) for a in f.args]))
    if cls is Equals:
        return Equals(binding.get(f.left, f.left), binding.get(f.right, f.right))
    if cls is Not:
        return Not(substitute(f.part, binding))
    if cls is And or cls is Or:
        return cls(tuple(substitute(p, binding) for p in f.parts))
    if cls is Imply:
        return Imply(substitute(f.condition, binding), substitute(f.then, binding))
    if cls is Exists or cls is Forall:
        own = {p.name for p in f.parameters}
        return cls(f.parameters, substitute(f.body, {k: v for k, v in binding.items() if k not in own}))
    raise TypeError(f"not a formula: {f!r}")


def _lower_type(t: TypeRef) -> TypeRef:
    return t.lower() if isinstance(t, str) else tuple(x.lower() for x in t)


def lower_parameters(parameters: Iterable[Parameter]) -> tuple[Parameter, ...]:
    return tuple(Parameter(p.name.lower(), _lower_type(p.type)) for p in parameters)


def lower_atom(a: Atom) -> Atom:
    return Atom(a.predicate.lower(), tuple(x.lower() for x in a.args))


def lower(f: Formula) -> Formula:
    """``f`` with every name (predicates, terms, variables, types) in lower case."""
    cls = f.__class__
    if cls is Atom:
        return lower_atom(f)
    if cls is Equals:
        return Equals(f.left.lower(), f.right.lower())
    if cls is Not:
        return Not(lower(f.part))
    if cls is And or cls is Or:
        return cls(tuple(lower(p) for p in f.parts))
    if cls is Imply:
        return Imply(lower(f.condition), lower(f.then))
    if cls is Exists or cls is Forall:
        return cls(lower_parameters(f.parameters), lower(f.body))
    raise TypeError(f"not a formula: {f!r}")


def lower_condition(c: Condition) -> Condition:
    return Condition(
        tuple(lower_atom(a) for a in c.positive), tuple(lower_atom(a) for a in c.negative),
        tuple((x.lower(), y.lower()) for x, y in c.equal), tuple((x.lower(), y.lower()) for x, y in c.not_equal),
        tuple(lower(f) for f in c.formulas),
    )


def lower_effect(e: ConditionalEffect) -> ConditionalEffect:
    return ConditionalEffect(lower_parameters(e.parameters), lower_condition(e.condition),
                             tuple(lower_atom(a) for a in e.add), tuple(lower_atom(a) for a in e.delete))


def lower_axiom(ax: Axiom) -> Axiom:
    return Axiom(lower_atom(ax.head), lower_parameters(ax.parameters), lower_condition(ax.body))


def nnf(f: Formula, negated: bool = False) -> Formula:
    """``f`` (or its negation) with negations only in front of atoms and equalities."""
    cls = f.__class__
    if cls is Atom or cls is Equals:
        return Not(f) if negated else f
    if cls is Not:
        return nnf(f.part, not negated)
    if cls is Imply:
        return nnf(Or((Not(f.condition), f.then)), negated)
    if cls is And or cls is Or:
        parts = tuple(nnf(p, negated) for p in f.parts)
        return And(parts) if (cls is And) != negated else Or(parts)
    if cls is Exists or cls is Forall:
        body = nnf(f.body, negated)
        return Exists(f.parameters, body) if (cls is Exists) != negated else Forall(f.parameters, body)
    raise TypeError(f"not a formula: {f!r}")


# --- evaluation --------------------------------------------------------------------------------
def holds(f: Formula, state: Container[Atom], binding: Binding = _EMPTY, objects_of: ObjectsOf | None = None) -> bool:
    """True when ``f`` holds in ``state`` with its free variables bound by ``binding``."""
    cls = f.__class__
    if cls is Atom:
        if binding and f.args:
            f = Atom(f.predicate, tuple([binding.get(a, a) for a in f.args]))
        return f in state
    if cls is Not:
        return not holds(f.part, state, binding, objects_of)
    if cls is And:
        for part in f.parts:
            if not holds(part, state, binding, objects_of):
                return False
        return True
    if cls is Or:
        for part in f.parts:
            if holds(part, state, binding, objects_of):
                return True
        return False
    if cls is Equals:
        return binding.get(f.left, f.left) == binding.get(f.right, f.right)
    if cls is Imply:
        return not holds(f.condition, state, binding, objects_of) or holds(f.then, state, binding, objects_of)
    if cls is Exists:
        body = f.body
        for b in bindings(f.parameters, binding, objects_of):
            if holds(body, state, b, objects_of):
                return True
        return False
    if cls is Forall:
        body = f.body
        for b in bindings(f.parameters, binding, objects_of):
            if not holds(body, state, b, objects_of):
                return False
        return True
    raise TypeError(f"not a formula: {f!r}")


def condition_holds(c: Condition, state: Container[Atom], binding: Binding = _EMPTY,
                    objects_of: ObjectsOf | None = None) -> bool:
    """True when every conjunct of ``c`` holds."""
    return holds(c.formula(), state, binding, objects_of) if c else True


# --- diagnostics -------------------------------------------------------------------------------
# A failure is (core, assignments, scope): the innermost failing text, the quantifier variables
# bound on the way to it ("?b = b2") and the outermost quantifier they belong to (PDDL text).
_Failure = tuple[str, list[str], str]


def _variables(parameters: Sequence[Parameter]) -> str:
    return ", ".join(p.name for p in parameters)


def _render(failure: _Failure) -> str:
    core, assignments, scope = failure
    return f"{core} for {', '.join(assignments)} in {scope}" if assignments else core


def _why(f: Formula, positive: bool, state: Container[Atom], binding: Binding, objects_of: ObjectsOf | None
         ) -> _Failure | None:
    """Why ``f`` (``positive``) or ``(not f)`` does not hold, or ``None`` when it does."""
    cls = f.__class__
    if cls is Atom or cls is Equals:
        if holds(f, state, binding, objects_of) == positive:
            return None
        text = str(substitute(f, binding))
        return (text if positive else f"(not {text})"), [], ""
    if cls is Not:
        return _why(f.part, not positive, state, binding, objects_of)
    if (cls is And and positive) or (cls is Or and not positive):  # every part must (not) hold
        for part in f.parts:
            failure = _why(part, positive, state, binding, objects_of)
            if failure is not None:
                return failure
        return None
    if cls is Or:  # positive: one part must hold
        if holds(f, state, binding, objects_of):
            return None
        return f"none of {substitute(f, binding)} holds", [], ""
    if cls is And or (cls is Imply and not positive):  # (not f): f must fail, and it holds
        if not holds(f, state, binding, objects_of):
            return None
        return f"{substitute(f, binding)} holds", [], ""
    if cls is Imply:
        if not holds(f.condition, state, binding, objects_of):
            return None
        failure = _why(f.then, True, state, binding, objects_of)
        if failure is None:
            return None
        core, assignments, scope = failure
        return f"{core} (since {substitute(f.condition, binding)} holds)", assignments, scope
    if cls is Exists or cls is Forall:
        own = f.parameters
        if (cls is Forall) == positive:  # every binding must make the body (not) hold
            for b in bindings(own, binding, objects_of):
                failure = _why(f.body, positive, state, b, objects_of)
                if failure is not None:
                    core, assignments, _ = failure
                    here = [f"{p.name} = {b[p.name]}" for p in own]
                    text = str(substitute(f, binding))
                    return core, here + assignments, text if positive else f"(not {text})"
            return None
        for b in bindings(own, binding, objects_of):  # some binding must make the body (not) hold
            if holds(f.body, state, b, objects_of) == positive:
                return None
        inner = {k: v for k, v in binding.items() if k not in {p.name for p in own}}
        body = substitute(f.body, inner)
        if positive:
            names = _variables(own)
            verb = "makes" if len(own) == 1 else "make"
            text = f"no {names} {verb} {body} hold"
            empty = [p for p in own if not (objects_of or _no_objects)(p.type)]
            if empty:
                text += f" (there is no object of type {_type_text(empty[0].type)})"
            return text, [], ""
        return f"every {_variables(own)} makes {body} hold", [], ""
    raise TypeError(f"not a formula: {f!r}")


def _type_text(t: TypeRef) -> str:
    return t if isinstance(t, str) else "(either " + " ".join(t) + ")"


def why_not(f: Formula, state: Container[Atom], binding: Binding = _EMPTY, objects_of: ObjectsOf | None = None
            ) -> str | None:
    """``None`` when ``f`` holds; else the innermost failing sub-formula in PDDL text, variables
    substituted, e.g. ``(clear b2) for ?b = b2 in (forall (?b - block) (clear ?b))``,
    ``none of (or (p a) (q a)) holds``, ``no ?x makes (p ?x) hold`` (at most :data:`WHY_LIMIT`
    characters).  A negated compound is explained by its negation normal form:
    ``(not (exists (?x) (p ?x)))`` fails with ``(not (p a)) for ?x = a in (not (exists ...))``,
    ``(not (and ...))`` with ``(and ...) holds``."""
    failure = _why(f, True, state, binding, objects_of)
    return None if failure is None else clip(_render(failure), WHY_LIMIT)


# --- derived predicates ------------------------------------------------------------------------
def _polarities(f: Formula, positive: bool = True) -> Iterator[tuple[str, bool]]:
    """(predicate, occurs positively in the NNF of ``f``) for every atom of ``f``."""
    cls = f.__class__
    if cls is Atom:
        yield f.predicate, positive
    elif cls is Not:
        yield from _polarities(f.part, not positive)
    elif cls is And or cls is Or:
        for part in f.parts:
            yield from _polarities(part, positive)
    elif cls is Imply:
        yield from _polarities(f.condition, not positive)
        yield from _polarities(f.then, positive)
    elif cls is Exists or cls is Forall:
        yield from _polarities(f.body, positive)


def stratify(axioms: Sequence[Axiom]) -> tuple[tuple[Axiom, ...], ...]:
    """The axioms grouped in strata, lowest first: a rule may use a derived predicate positively
    when it is of its own stratum or a lower one, negatively (in negation normal form) only when
    it is of a lower one.  Raises :class:`SctError` naming a predicate that depends on its own
    negation."""
    derived = list(dict.fromkeys(a.head.predicate for a in axioms))
    uses: dict[str, set[tuple[str, bool]]] = {p: set() for p in derived}  # head -> (predicate, negated)
    for ax in axioms:
        if ax.body:
            uses[ax.head.predicate].update((p, not pos) for p, pos in _polarities(ax.body.formula()) if p in uses)

    def reaches(start: str) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            for p, _ in uses[todo.pop()]:
                if p not in seen:
                    seen.add(p)
                    todo.append(p)
        return seen

    for head in derived:
        for p, negated in sorted(uses[head]):
            if negated and (p == head or head in reaches(p)):
                via = "" if p == head else f" (through '{p}')"
                raise SctError(f"derived predicate '{head}' depends on its own negation{via}: "
                               "the axioms are not stratified")
    stratum = dict.fromkeys(derived, 0)
    changed = True
    while changed:  # terminates: without a negative cycle, strata are longest paths in a DAG
        changed = False
        for head in derived:
            for p, negated in uses[head]:
                need = stratum[p] + negated
                if need > stratum[head]:
                    stratum[head], changed = need, True
    layers = sorted(set(stratum.values()))
    return tuple(tuple(ax for ax in axioms if stratum[ax.head.predicate] == k) for k in layers)


def _lift(parameters: Sequence[Parameter], body: Formula | None) -> tuple[list[Parameter], list[Formula]]:
    """A rule body as rule variables and conjuncts: a top-level ``exists`` gives its variables
    to the rule (renamed apart), so they are joined like the head's."""
    variables, conjuncts = list(parameters), []
    names = {p.name for p in variables}

    def flatten(f: Formula) -> None:
        if f.__class__ is And:
            for part in f.parts:
                flatten(part)
        elif f.__class__ is Exists:
            renames = {}
            for p in f.parameters:
                name, k = p.name, 0
                while name in names:
                    k += 1
                    name = f"{p.name}#{k}"
                names.add(name)
                renames[p.name] = name
                variables.append(Parameter(name, p.type))
            flatten(substitute(f.body, {k: v for k, v in renames.items() if k != v}))
        else:
            conjuncts.append(f)

    if body is not None:
        flatten(body)
    return variables, conjuncts


#: an axiom body is split into at most this many rules (see ``_split``)
MAX_SPLIT_RULES = 16


def _disjuncts(f: Formula) -> list[Formula]:
    """Formulas whose disjunction is ``f``: an ``or`` pushed out through ``and`` and ``exists``
    (``f`` itself when that would give more than :data:`MAX_SPLIT_RULES`)."""
    cls = f.__class__
    if cls is Or:
        out = [d for part in f.parts for d in _disjuncts(part)]
    elif cls is Exists:
        out = [Exists(f.parameters, d) for d in _disjuncts(f.body)]
    elif cls is And:
        rows: list[tuple[Formula, ...]] = [()]
        for part in f.parts:
            options = _disjuncts(part)
            if len(rows) * len(options) > MAX_SPLIT_RULES:
                return [f]
            rows = [row + (d,) for row in rows for d in options]
        out = [And(row) for row in rows]
    else:
        return [f]
    return out if len(out) <= MAX_SPLIT_RULES else [f]


def _split(axiom: Axiom) -> list[Axiom]:
    """``axiom`` as rules whose bodies have no ``or`` at the top, so that each is evaluated by
    joins over its own atoms instead of enumerating every binding the ``or`` leaves open."""
    if not axiom.body:
        return [axiom]
    parts = _disjuncts(axiom.body.formula())
    if len(parts) == 1:
        return [axiom]
    return [Axiom(axiom.head, axiom.parameters, Condition(formulas=(part,))) for part in parts]


class _Rule:
    """One axiom ready for evaluation: rule variables, conjuncts and the joins to run."""

    __slots__ = ("conjuncts", "deltas", "head", "join", "opaque")

    def __init__(self, axiom: Axiom, heads: set[str]):
        body = axiom.body.formula() if axiom.body else None
        variables, conjuncts = _lift(axiom.parameters, body)
        self.head = axiom.head
        self.conjuncts = tuple(conjuncts)
        self.join = Join(variables, conjuncts)
        # semi-naive: a new atom of this stratum can make the rule fire through each positive
        # atom of a head predicate; recursion inside a formula conjunct is evaluated naively.
        recursive = [c for c in conjuncts if c.__class__ is Atom and c.predicate in heads]
        self.deltas = tuple((a.predicate, Join(variables, conjuncts, first=a)) for a in dict.fromkeys(recursive))
        self.opaque = any(p in heads for c in conjuncts if c.__class__ is not Atom for p, _ in _polarities(c))


class AxiomProgram:
    """A domain's axioms, stratified once, ready to close many states (see :func:`derive`).

    Each stratum is evaluated semi-naively: one pass over every rule, then passes that only
    join the atoms derived in the previous pass, until none is new."""

    def __init__(self, axioms: Sequence[Axiom]):
        self.predicates = frozenset(a.head.predicate for a in axioms)
        self.layers: list[list[_Rule]] = []
        for layer in stratify(axioms):
            heads = {ax.head.predicate for ax in layer}
            self.layers.append([_Rule(part, heads) for ax in layer for part in _split(ax)])

    def __call__(self, state: Iterable[Atom], objects_of: ObjectsOf | None) -> frozenset[Atom]:
        """``state`` (its atoms of derived predicates dropped) with every derived atom that holds."""
        if not self.layers:
            return state if isinstance(state, frozenset) else frozenset(state)
        derived = self.predicates
        current = {a for a in state if a.predicate not in derived}
        index = AtomIndex(current)
        sets = TypeSets(objects_of)

        def fire(rule: _Rule, candidates: Iterable[dict[str, str]], new: list[Atom]) -> None:
            head, conjuncts = rule.head, rule.conjuncts
            for b in candidates:
                atom = Atom(head.predicate, tuple([b.get(a, a) for a in head.args])) if head.args else head
                if atom in current:
                    continue
                for c in conjuncts:
                    if not holds(c, current, b, objects_of):
                        break
                else:
                    current.add(atom)
                    index.add(atom)
                    new.append(atom)

        for rules in self.layers:
            new: list[Atom] = []
            for rule in rules:
                fire(rule, rule.join.bindings(index, objects_of, sets), new)
            while new and any(rule.deltas or rule.opaque for rule in rules):
                delta, new = new, []
                by_predicate: dict[str, list[Atom]] = {}
                for atom in delta:
                    by_predicate.setdefault(atom.predicate, []).append(atom)
                for rule in rules:
                    if rule.opaque:
                        fire(rule, rule.join.bindings(index, objects_of, sets), new)
                        continue
                    for predicate, join in rule.deltas:
                        if predicate in by_predicate:
                            fire(rule, join.bindings(index, objects_of, sets, by_predicate[predicate]), new)
        return frozenset(current)


@lru_cache(maxsize=64)
def _program(axioms: tuple[Axiom, ...]) -> AxiomProgram:
    return AxiomProgram(axioms)


def derive(state: Iterable[Atom], domain: Domain, objects_of: ObjectsOf | None) -> frozenset[Atom]:
    """``state`` closed under ``domain``'s axioms: its basic atoms (atoms of derived predicates
    in it are dropped) and every derived atom that holds.  Strata are computed from the polarity
    of derived atoms in the rule bodies' negation normal form; each stratum is a least fixpoint
    over the head bindings by type.  Raises :class:`SctError` for a negative cycle."""
    return _program(tuple(domain.axioms))(state, objects_of)


# --- effects -----------------------------------------------------------------------------------
def fired(schema: ActionSchema, binding: Binding, state: Container[Atom], objects_of: ObjectsOf | None
          ) -> tuple[frozenset[Atom], frozenset[Atom]]:
    """``(add, delete)``: the atoms ``schema`` under ``binding`` adds and deletes in ``state``:
    its plain effects, and each conditional effect for every binding of its variables (over
    their types) under which its condition holds in ``state`` (the state before the step; pass
    it with its derived atoms).  The successor is ``(state - delete) | add``: add wins."""
    add = [a.substitute(binding) for a in schema.add]
    delete = [a.substitute(binding) for a in schema.delete]
    for effect in schema.conditional:
        condition = effect.condition.formula() if effect.condition else None
        for b in bindings(effect.parameters, binding, objects_of):
            if condition is None or holds(condition, state, b, objects_of):
                add.extend(a.substitute(b) for a in effect.add)
                delete.extend(a.substitute(b) for a in effect.delete)
    return frozenset(add), frozenset(delete)


__all__ = [
    "EMPTY_BINDING", "WHY_LIMIT", "AtomIndex", "AxiomProgram", "Binding", "Join", "ObjectIndex", "ObjectsOf", "TypeSets", "bindings",
    "condition_holds", "conjuncts_of", "derive", "fired", "holds", "lower", "lower_atom", "lower_axiom", "lower_condition", "lower_effect",
    "lower_parameters", "nnf", "stratify", "substitute", "why_not",
]

"""Relaxed-reachability grounding: which ground actions can ever fire (delete effects ignored).

A semi-naive fixpoint: every newly reached fact triggers the schemas whose positive
preconditions it matches, and the remaining preconditions are joined against the facts
reached so far.  A ground action is found when the last of its preconditions is reached,
so each join starts from a new fact.  Types, (in)equalities and static negative
preconditions are checked while binding; fluent negative preconditions are ignored (the
relaxation), so the result over-approximates the reachable actions, as grounders do.

Everything is plain tuples: facts are argument tuples per predicate, a partial binding is
the tuple of values in the order a join plan binds its variables (constants first), and
each join step looks candidates up in a table keyed by the already-bound positions whose
entries are just the values of the unbound positions, so extending a binding is one tuple
concatenation.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from itertools import product
from operator import itemgetter

from ..budget import check
from ..model import ActionSchema, Atom, Task, is_variable

#: A ground atom as a plain tuple ``(predicate, arg, ...)``: cheap to hash and compare.
Fact = tuple
#: Picks values out of a tuple, always returning a tuple (``itemgetter`` returns a bare
#: value for one position).
Getter = Callable[[tuple], tuple]


def tuple_getter(positions: tuple[int, ...]) -> Getter:
    """A callable returning ``tuple(values[p] for p in positions)``, at C speed."""
    if len(positions) > 1:
        return itemgetter(*positions)
    if positions:
        p = positions[0]
        return lambda values: (values[p],)
    return lambda values: ()


def key_getter(positions: tuple[int, ...]) -> Callable[[tuple], object]:
    """A callable returning a hashable key for the values at ``positions``: the bare value for
    one position (``itemgetter``'s, no tuple built), else a tuple."""
    return itemgetter(*positions) if positions else (lambda values: ())


def fluent_predicates(task: Task) -> frozenset[str]:
    """Predicates some action adds or deletes, conditionally or not; the others are static
    (derived predicates are neither: see ``Domain.derived``)."""
    out = {a.predicate for s in task.domain.actions.values() for a in (*s.add, *s.delete)}
    out.update(a.predicate for s in task.domain.actions.values() for e in s.conditional for a in (*e.add, *e.delete))
    return frozenset(out)


class _FactIndex:
    """Reached facts per predicate, and per (predicate, bound positions) a table from the
    values at those positions to the values at the other positions."""

    def __init__(self) -> None:
        self._tables: dict[str, list[tuple[Getter, Getter, dict]]] = {}
        self._by_key: dict[tuple[str, tuple[int, ...]], dict] = {}

    def table(self, predicate: str, arity: int, positions: tuple[int, ...]) -> dict:
        key = (predicate, positions)
        if key not in self._by_key:
            rest = tuple(i for i in range(arity) if i not in positions)
            self._by_key[key] = {}
            self._tables.setdefault(predicate, []).append(
                (key_getter(positions), tuple_getter(rest), self._by_key[key]))
        return self._by_key[key]

    def add(self, predicate: str, args: tuple) -> None:
        for key_of, rest_of, table in self._tables.get(predicate, ()):
            key = key_of(args)
            if key in table:
                table[key].append(rest_of(args))
            else:
                table[key] = [rest_of(args)]


@dataclass(frozen=True, slots=True)
class _Step:
    """Join one precondition atom: bound values -> candidate values for its free positions."""

    table: dict
    key: Callable[[tuple], object]  # the lookup key (see key_getter), from the binding so far
    checks: tuple[tuple[int, frozenset[str] | None, int], ...]  # (free value, type, same as value)


class _Trigger:
    """One positive precondition a new fact can match, and the join of the others.

    A binding is a tuple: ``None`` (the value of parameters no precondition binds), the
    schema's constants, then the values of the variables in the order the join binds them.
    """

    def __init__(self, atom: Atom, others: list[Atom], grounder: _SchemaGrounder, index: _FactIndex):
        self.arity = len(atom.args)
        self.const_checks = tuple((i, t) for i, t in enumerate(atom.args) if not is_variable(t))
        order: list = [None, *grounder.constants]
        self.prefix = (None, *grounder.constants)
        first, start_checks = [], []
        for i, t in enumerate(atom.args):
            if not is_variable(t):
                continue
            if t in order:  # repeated in the trigger atom: must equal its first value
                start_checks.append((i, None, order.index(t) - len(self.prefix)))
            else:
                start_checks.append((i, grounder.domain_of(t), -1))
                order.append(t)
                first.append(i)
        self.first = tuple_getter(tuple(first))
        self.start_checks = tuple(c for c in start_checks if c[1] is not None or c[2] >= 0)
        self.steps: list[_Step] = []
        remaining = list(others)
        while remaining:  # most-bound atom first, then the one binding fewest new variables
            bound = set(order)
            best = max(remaining, key=lambda a: (sum(1 for t in a.args if not is_variable(t) or t in bound),
                                                 -len(set(a.args) - bound)))
            remaining.remove(best)
            key_pos = tuple(i for i, t in enumerate(best.args) if not is_variable(t) or t in bound)
            key = key_getter(tuple(order.index(best.args[i]) for i in key_pos))
            checks, first_k = [], {}
            for k, i in enumerate(i for i in range(len(best.args)) if i not in key_pos):
                t = best.args[i]
                if t in first_k:  # a variable repeated among the free positions
                    checks.append((k, None, first_k[t]))
                    order.append((t, k))  # a filler for the repeated slot keeps later binding positions aligned
                else:
                    first_k[t] = k
                    checks.append((k, grounder.domain_of(t), -1))
                    order.append(t)
            self.steps.append(_Step(index.table(best.predicate, len(best.args), key_pos), key,
                                    tuple(c for c in checks if c[1] is not None or c[2] >= 0)))
        #: the parameter tuple from a full binding (None for parameters left unbound)
        self.params = tuple_getter(tuple(order.index(v) if v in order else 0 for v in grounder.param_names))

    def bindings(self, args: tuple) -> list[tuple]:
        """Parameter tuples of the bindings whose trigger atom is the fact ``args``."""
        if len(args) != self.arity:
            return []
        for i, t in self.const_checks:
            if args[i] != t:
                return []
        start = self.first(args)
        for k, domain, same in self.start_checks:
            if (args[k] != start[same]) if same >= 0 else (args[k] not in domain):
                return []
        partial = [self.prefix + start]
        for step in self.steps:
            check()  # one new fact may extend to very many partial bindings
            table, key, checks, out = step.table, step.key, step.checks, []
            for binding in partial:
                candidates = table.get(key(binding))
                if not candidates:
                    continue
                if not checks:
                    out += [binding + values for values in candidates]
                    continue
                for values in candidates:
                    for k, domain, same in checks:
                        if (values[k] != values[same]) if same >= 0 else (values[k] not in domain):
                            break
                    else:
                        out.append(binding + values)
            if not out:
                return []
            partial = out
        return list(map(self.params, partial))


class _SchemaGrounder:
    """The triggers and binding checks of one action schema."""

    def __init__(self, schema: ActionSchema, objects_of, universe: frozenset[str], static_init: set[Fact],
                 fluents: frozenset[str], index: _FactIndex):
        self.schema = schema
        params = tuple(p.name for p in schema.parameters)
        self.param_names = params
        pre = schema.precondition
        terms = [t for a in (*pre.positive, *pre.negative, *schema.add) for t in a.args]
        terms += [t for pair in (*pre.equal, *pre.not_equal) for t in pair]
        self.constants = tuple(dict.fromkeys(t for t in terms if not is_variable(t)))
        self._domains = {p.name: objects_of(p.type) for p in schema.parameters}
        self._universe = universe
        positive = list(pre.positive)
        self.triggers: dict[str, list[_Trigger]] = {}
        for i, atom in enumerate(positive):
            self.triggers.setdefault(atom.predicate, []).append(
                _Trigger(atom, positive[:i] + positive[i + 1:], self, index))
        self.positive = bool(positive)
        bound = {t for a in positive for t in a.args}
        #: parameters no positive precondition binds: enumerated over their type
        self.unbound = tuple((k, sorted(self._domains[v])) for k, v in enumerate(params) if v not in bound)
        # values: the parameters in order, then the constants
        slot = {v: k for k, v in enumerate(params)} | {c: len(params) + k for k, c in enumerate(self.constants)}
        self.equal = tuple((slot[x], slot[y]) for x, y in pre.equal)
        self.not_equal = tuple((slot[x], slot[y]) for x, y in pre.not_equal)
        self.static_negative = tuple((a.predicate, tuple_getter(tuple(slot[t] for t in a.args)))
                                     for a in pre.negative if a.predicate not in fluents)
        self.static_init = static_init
        self.adds = tuple((a.predicate, tuple_getter(tuple(slot[t] for t in a.args))) for a in schema.add)

    def domain_of(self, variable: str) -> frozenset[str] | None:
        """The objects ``variable`` may take; None when any term passes (no check needed)."""
        domain = self._domains.get(variable)
        return None if domain is None or domain >= self._universe else domain

    def complete(self, args_list: list[tuple]) -> list[tuple]:
        """Fill in the unbound parameters, then apply the (in)equality and static checks."""
        if self.unbound:
            filled = []
            for args in args_list:
                check()  # the product over the unbound parameters' types may be large
                for values in product(*(objs for _, objs in self.unbound)):
                    row = list(args)
                    for (k, _), value in zip(self.unbound, values):
                        row[k] = value
                    filled.append(tuple(row))
            args_list = filled
        if not (self.equal or self.not_equal or self.static_negative):
            return args_list
        out = []
        for args in args_list:
            values = args + self.constants
            if any(values[x] != values[y] for x, y in self.equal):
                continue
            if any(values[x] == values[y] for x, y in self.not_equal):
                continue
            if any((p, *get(values)) in self.static_init for p, get in self.static_negative):
                continue
            out.append(args)
        return out


def _objects_by_type(task: Task):
    objects = sorted(task.objects.items())
    cache: dict = {}

    def objects_of(type_ref) -> frozenset[str]:
        if type_ref not in cache:
            cache[type_ref] = frozenset(o for o, t in objects if task.domain.is_subtype(t, type_ref))
        return cache[type_ref]

    return objects_of


def reachable(task: Task, schemas: Sequence[ActionSchema] | None = None, fluents: frozenset[str] | None = None,
              static_facts: Iterable[Atom] = (),
              ) -> tuple[dict[str, dict[tuple, None]], dict[str, list[tuple[str, ...]]]]:
    """Relaxed-reachable facts (per predicate, their argument tuples) and, per schema, its
    reachable parameter tuples.

    ``schemas`` default to the domain's actions; a grounder of ADL passes STRIPS-shaped rules
    instead (conditional effects and axioms as schemas of their own, see ``compile``), and
    ``fluents``, the predicates those rules can make true (the others are static), and
    ``static_facts``, static atoms beyond the initial state's (the true static derived atoms).
    """
    schemas = list(task.domain.actions.values()) if schemas is None else schemas
    fluents = fluent_predicates(task) if fluents is None else fluents
    init = sorted((a.predicate, a.args) for a in (*task.problem.init, *static_facts))  # sorted: the same order every run
    static_init = {(p, *args) for p, args in init if p not in fluents}
    objects_of = _objects_by_type(task)
    universe = frozenset(task.objects) | {t for _, args in init for t in args} | {
        t for s in schemas for a in s.add for t in a.args if not is_variable(t)}
    index = _FactIndex()
    grounders = [_SchemaGrounder(s, objects_of, universe, static_init, fluents, index) for s in schemas]
    seen: dict[str, dict[tuple, None]] = {}
    queue: list[tuple[str, tuple]] = []
    found: dict[str, dict[tuple[str, ...], None]] = {g.schema.name: {} for g in grounders}

    def reach(predicate: str, args: tuple) -> None:
        facts = seen.get(predicate)
        if facts is None:
            facts = seen[predicate] = {}
        if args not in facts:
            facts[args] = None
            queue.append((predicate, args))

    def record(g: _SchemaGrounder, args_list: list[tuple]) -> None:
        bucket = found[g.schema.name]
        consts = g.constants
        for args in args_list:
            if args in bucket:
                continue
            bucket[args] = None
            values = args + consts
            for predicate, get in g.adds:
                reach(predicate, get(values))

    for predicate, args in init:
        reach(predicate, args)
    for g in grounders:
        if not g.positive:
            record(g, g.complete([tuple([None] * len(g.param_names))]))
    triggered_by: dict[str, list[tuple[_SchemaGrounder, _Trigger]]] = {}
    for g in grounders:
        for predicate, triggers in g.triggers.items():
            triggered_by.setdefault(predicate, []).extend((g, t) for t in triggers)
    head = 0
    while head < len(queue):
        check()
        predicate, args = queue[head]
        head += 1
        index.add(predicate, args)
        for g, trigger in triggered_by.get(predicate, ()):
            bindings = trigger.bindings(args)
            if bindings:
                record(g, g.complete(bindings))
    return seen, {name: list(b) for name, b in found.items()}

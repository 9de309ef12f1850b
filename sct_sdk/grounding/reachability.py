"""Relaxed-reachability grounding: which ground actions can ever fire (delete effects ignored).

A semi-naive fixpoint: every newly reached atom triggers the schemas whose positive
preconditions it matches, and the remaining preconditions are joined against the atoms
reached so far.  A ground action is found exactly when the last of its preconditions is
reached, so each join works on new facts only.  Types, (in)equalities and static negative
preconditions are checked while binding; fluent negative preconditions are ignored (the
relaxation), so the result over-approximates the reachable actions, as grounders do.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

from ..model import ActionSchema, Atom, Task, is_variable

#: A ground atom as a plain tuple ``(predicate, arg, ...)``: cheap to hash and compare.
Fact = tuple


@dataclass(frozen=True, slots=True)
class _JoinStep:
    """Match one precondition atom: look up facts by the already-bound positions."""

    predicate: str
    key_positions: tuple[int, ...]
    key_terms: tuple[str, ...]  # variables (looked up in the binding) or constants
    free: tuple[tuple[int, str], ...]  # (position, variable) bound by this step


def fluent_predicates(task: Task) -> frozenset[str]:
    """Predicates some action adds or deletes; the others are static."""
    return frozenset(a.predicate for s in task.domain.actions.values() for a in (*s.add, *s.delete))


def _join_plan(atoms: list[Atom], bound: set[str]) -> tuple[_JoinStep, ...]:
    """Order ``atoms`` greedily, most-bound first, and describe each lookup."""
    remaining, steps, bound = list(atoms), [], set(bound)
    while remaining:
        best = max(remaining, key=lambda a: (sum(1 for t in a.args if not is_variable(t) or t in bound),
                                             -len(set(a.args) - bound)))
        remaining.remove(best)
        key_pos = tuple(i for i, t in enumerate(best.args) if not is_variable(t) or t in bound)
        free = tuple((i, t) for i, t in enumerate(best.args) if i not in key_pos)
        steps.append(_JoinStep(best.predicate, key_pos, tuple(best.args[i] for i in key_pos), free))
        bound |= {t for t in best.args if is_variable(t)}
    return tuple(steps)


class _FactIndex:
    """Reached facts, indexed by predicate and by the values at chosen argument positions."""

    def __init__(self) -> None:
        self._patterns: dict[str, list[tuple[int, ...]]] = {}
        self._tables: dict[tuple[str, tuple[int, ...]], dict[tuple, list[tuple]]] = {}

    def register(self, predicate: str, positions: tuple[int, ...]) -> None:
        if (predicate, positions) not in self._tables:
            self._patterns.setdefault(predicate, []).append(positions)
            self._tables[(predicate, positions)] = {}

    def add(self, fact: Fact) -> None:
        args = fact[1:]
        for positions in self._patterns.get(fact[0], ()):
            key = tuple(args[i] for i in positions)
            self._tables[(fact[0], positions)].setdefault(key, []).append(args)

    def lookup(self, predicate: str, positions: tuple[int, ...], key: tuple) -> list[tuple]:
        return self._tables[(predicate, positions)].get(key, [])


class _SchemaGrounder:
    """The join plans and binding checks of one action schema."""

    def __init__(self, schema: ActionSchema, task: Task, objects_of: dict, static_init: set[Fact],
                 static_preds: frozenset[str]):
        self.schema = schema
        self.param_names = tuple(p.name for p in schema.parameters)
        self.domains = {p.name: objects_of(p.type) for p in schema.parameters}
        pre = schema.precondition
        self.positive = list(pre.positive)
        self.static_negative = [a for a in pre.negative if a.predicate in static_preds]
        self.static_init = static_init
        self.equal, self.not_equal = pre.equal, pre.not_equal
        # one join plan per precondition position that a new fact can trigger
        self.triggers: dict[str, list[tuple[Atom, tuple[_JoinStep, ...]]]] = {}
        for i, atom in enumerate(self.positive):
            rest = self.positive[:i] + self.positive[i + 1:]
            plan = _join_plan(rest, {t for t in atom.args if is_variable(t)})
            self.triggers.setdefault(atom.predicate, []).append((atom, plan))
        self.unbound = tuple(v for v in self.param_names
                             if all(v not in a.args for a in self.positive))

    def register_patterns(self, index: _FactIndex) -> None:
        for entries in self.triggers.values():
            for _, plan in entries:
                for step in plan:
                    index.register(step.predicate, step.key_positions)

    def _bind(self, terms: tuple, values: tuple, binding: dict) -> dict | None:
        """Extend ``binding`` so ``terms`` match ``values``, or None when they cannot."""
        out = binding
        for term, value in zip(terms, values):
            if not is_variable(term):
                if term != value:
                    return None
                continue
            have = out.get(term)
            if have is None:
                domain = self.domains.get(term)
                if domain is not None and value not in domain:
                    return None
                if out is binding:
                    out = dict(binding)
                out[term] = value
            elif have != value:
                return None
        return dict(out) if out is binding else out

    def _join(self, plan: tuple[_JoinStep, ...], k: int, binding: dict, index: _FactIndex) -> Iterator[dict]:
        if k == len(plan):
            yield binding
            return
        step = plan[k]
        key = tuple(binding.get(t, t) for t in step.key_terms)
        for args in index.lookup(step.predicate, step.key_positions, key):
            extended = self._bind(tuple(v for _, v in step.free), tuple(args[i] for i, _ in step.free), binding)
            if extended is not None:
                yield from self._join(plan, k + 1, extended, index)

    def _complete(self, binding: dict) -> Iterator[tuple[str, ...]]:
        """Enumerate parameters no precondition binds, then apply the remaining checks."""
        if self.unbound:
            for v in self.unbound:
                if v not in binding:
                    for obj in sorted(self.domains[v]):
                        yield from self._complete({**binding, v: obj})
                    return
        value = lambda t: binding.get(t, t)  # noqa: E731
        if any(value(x) != value(y) for x, y in self.equal):
            return
        if any(value(x) == value(y) for x, y in self.not_equal):
            return
        for atom in self.static_negative:
            if (atom.predicate, *(value(t) for t in atom.args)) in self.static_init:
                return
        yield tuple(binding[v] for v in self.param_names)

    def fire(self, fact: Fact, index: _FactIndex) -> Iterator[tuple[str, ...]]:
        """Ground actions whose precondition ``fact`` completes."""
        for atom, plan in self.triggers.get(fact[0], ()):
            if len(atom.args) != len(fact) - 1:
                continue
            start = self._bind(atom.args, fact[1:], {})
            if start is None:
                continue
            for binding in self._join(plan, 0, start, index):
                yield from self._complete(binding)

    def fire_unconditioned(self) -> Iterator[tuple[str, ...]]:
        """Ground actions of a schema without positive preconditions."""
        if not self.positive:
            yield from self._complete({})


def _objects_by_type(task: Task):
    objects = sorted(task.objects.items())
    cache: dict = {}

    def objects_of(type_ref) -> frozenset[str]:
        if type_ref not in cache:
            cache[type_ref] = frozenset(o for o, t in objects if task.domain.is_subtype(t, type_ref))
        return cache[type_ref]

    return objects_of


def reachable(task: Task) -> tuple[list[Fact], dict[str, list[tuple[str, ...]]]]:
    """Relaxed-reachable facts (init first) and, per schema, its reachable argument tuples."""
    fluents = fluent_predicates(task)
    static_preds = frozenset(task.domain.predicates) - fluents
    init = sorted((a.predicate, *a.args) for a in task.problem.init)
    static_init = {f for f in init if f[0] not in fluents}
    objects_of = _objects_by_type(task)
    grounders = [_SchemaGrounder(s, task, objects_of, static_init, static_preds)
                 for s in task.domain.actions.values()]
    index = _FactIndex()
    for g in grounders:
        g.register_patterns(index)
    seen: set[Fact] = set(init)
    queue: list[Fact] = list(init)
    found: dict[str, dict[tuple[str, ...], None]] = {g.schema.name: {} for g in grounders}

    def record(g: _SchemaGrounder, args: tuple[str, ...]) -> None:
        bucket = found[g.schema.name]
        if args in bucket:
            return
        bucket[args] = None
        binding = dict(zip(g.param_names, args))
        for atom in g.schema.add:
            fact = (atom.predicate, *(binding.get(t, t) for t in atom.args))
            if fact not in seen:
                seen.add(fact)
                queue.append(fact)

    for g in grounders:
        for args in g.fire_unconditioned():
            record(g, args)
    triggered_by: dict[str, list[_SchemaGrounder]] = {}
    for g in grounders:
        for predicate in g.triggers:
            triggered_by.setdefault(predicate, []).append(g)
    head = 0
    while head < len(queue):
        fact = queue[head]
        head += 1
        index.add(fact)
        for g in triggered_by.get(fact[0], ()):
            for args in g.fire(fact, index):
                record(g, args)
    return queue, {name: list(b) for name, b in found.items()}

"""``compile_task``: ground a lifted task once into a :class:`CompiledTask`."""

from __future__ import annotations

import gc
import time
from collections.abc import Iterator
from contextlib import contextmanager

from ..errors import SctError
from ..model import ActionSchema, Atom, Step, Task, is_variable
from .compiled import CompiledTask
from .reachability import fluent_predicates, key_getter, reachable


def _mask(indices) -> int:
    bits = 0
    for i in indices:
        bits |= 1 << i
    return bits


@contextmanager
def _no_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector: grounding builds many small tuples and lists but no
    cycles, and the collections its allocations trigger would traverse them again and again."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


class _FactGrounder:
    """Bit indices of a schema's fluent literals for one argument tuple, without building Atoms."""

    def __init__(self, schema: ActionSchema, index: dict[str, dict], fluents: frozenset[str]):
        params = [p.name for p in schema.parameters]
        constants: list[str] = []

        def slot(term: str) -> int:
            if is_variable(term):
                return params.index(term)
            if term not in constants:
                constants.append(term)
            return len(params) + constants.index(term)

        def templates(atoms) -> tuple[tuple[dict, object], ...]:
            return tuple((index.get(a.predicate, {}), key_getter(tuple(slot(t) for t in a.args)))
                         for a in atoms if a.predicate in fluents)

        pre = schema.precondition
        self.pre, self.neg = templates(pre.positive), templates(pre.negative)
        self.add, self.delete = templates(schema.add), templates(schema.delete)
        self.constants = tuple(constants)

    def __call__(self, args: tuple[str, ...]) -> tuple[list[int], list[int], list[int], list[int]]:
        """Fact indices of the positive and negative preconditions, adds and deletes;
        unreachable facts are left out."""
        values = args + self.constants
        pre = [table[get(values)] for table, get in self.pre]
        neg = [table[key] for table, get in self.neg if (key := get(values)) in table]
        add = [table[get(values)] for table, get in self.add]
        delete = [table[key] for table, get in self.delete if (key := get(values)) in table]
        return pre, neg, add, delete


def _cost_of(schema: ActionSchema, binding: dict, task: Task) -> float:
    cost = schema.cost
    if isinstance(cost, Atom):
        ground = cost.substitute(binding)
        try:
            return float(task.problem.function_values[ground])
        except KeyError:
            raise SctError(f"action {schema.name}: cost {ground} has no value in the problem's :init") from None
    return float(cost)


def compile_task(task: Task) -> CompiledTask:
    """Ground ``task`` by relaxed reachability and compile it to bitsets."""
    with _no_gc():
        return _compile(task)


def _compile(task: Task) -> CompiledTask:
    started = time.perf_counter()
    fluents = fluent_predicates(task)
    facts, bindings = reachable(task)
    fluent_facts = sorted((p, args) for p, table in facts.items() if p in fluents for args in table)
    atoms = tuple(Atom(p, args) for p, args in fluent_facts)
    index = {atom: i for i, atom in enumerate(atoms)}
    fact_index: dict[str, dict] = {}  # per predicate: key_getter's key of the arguments -> index
    for i, (p, args) in enumerate(fluent_facts):
        fact_index.setdefault(p, {})[args[0] if len(args) == 1 else args] = i
    static_atoms = frozenset(a for a in task.problem.init if a.predicate not in fluents)
    # Without action costs every action costs 1; with them, an action without a cost costs 0.
    default_cost = 0.0 if task.domain.has_action_costs else 1.0

    steps, pre_atoms, add_atoms, costs = [], [], [], []
    pre_m, neg_m, add_m, del_m = [], [], [], []
    for schema in sorted(task.domain.actions.values(), key=lambda s: s.name):
        ground = _FactGrounder(schema, fact_index, fluents)
        params = [p.name for p in schema.parameters]
        for args in sorted(bindings[schema.name]):
            pre, neg, add, delete = ground(args)
            pre = tuple(sorted(set(pre))) if len(pre) > 1 else tuple(pre)
            if neg and not set(pre).isdisjoint(neg):
                continue  # requires an atom both true and false: never applicable
            add = tuple(sorted(set(add))) if len(add) > 1 else tuple(add)
            steps.append(Step(schema.name, args))
            costs.append(default_cost if schema.cost is None else _cost_of(schema, dict(zip(params, args)), task))
            pre_atoms.append(pre)
            add_atoms.append(add)
            pre_m.append(_mask(pre))
            neg_m.append(_mask(neg))
            add_bits = _mask(add)
            add_m.append(add_bits)
            del_m.append(_mask(delete) & ~add_bits)
    required_by: list[list[int]] = [[] for _ in atoms]
    for o, pre in enumerate(pre_atoms):
        for i in pre:
            required_by[i].append(o)

    goal = task.problem.goal
    reachable_goal = all(x == y for x, y in _ground_terms(goal.equal)) and not any(
        x == y for x, y in _ground_terms(goal.not_equal))
    goal_pos = goal_neg = 0
    for atom in goal.positive:
        if atom.predicate in fluents:
            if atom in index:
                goal_pos |= 1 << index[atom]
            else:
                reachable_goal = False
        elif atom not in static_atoms:
            reachable_goal = False
    for atom in goal.negative:
        if atom.predicate in fluents:
            if atom in index:
                goal_neg |= 1 << index[atom]
        elif atom in static_atoms:
            reachable_goal = False
    init = _mask(index[a] for a in task.problem.init if a.predicate in fluents)
    steps = tuple(steps)
    costs = tuple(costs)
    return CompiledTask(
        atoms=atoms, static_atoms=static_atoms, init=init, goal_pos=goal_pos, goal_neg=goal_neg,
        goal_reachable=reachable_goal, pre=tuple(pre_m), neg=tuple(neg_m), add=tuple(add_m),
        delete=tuple(del_m), cost=costs, steps=steps, pre_atoms=tuple(pre_atoms), add_atoms=tuple(add_atoms),
        required_by=tuple(map(tuple, required_by)), unit_cost=all(c == 1.0 for c in costs),
        stats={"grounding_s": time.perf_counter() - started, "operators": len(steps), "atoms": len(atoms)},
        _atom_index=index, _step_index={s: o for o, s in enumerate(steps)},
    )


def _ground_terms(pairs):
    """Goal (in)equalities: goals are ground, so terms are objects (variables never match)."""
    for x, y in pairs:
        if is_variable(x) or is_variable(y):
            raise SctError(f"goal compares a variable: (= {x} {y})")
        yield x, y

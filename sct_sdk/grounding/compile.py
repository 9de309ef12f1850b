"""``compile_task``: ground a lifted task once into a :class:`CompiledTask`."""

from __future__ import annotations

import time

from ..errors import SctError
from ..model import ActionSchema, Atom, Step, Task, is_variable
from .compiled import CompiledTask
from .reachability import fluent_predicates, reachable


def _mask(indices) -> int:
    bits = 0
    for i in indices:
        bits |= 1 << i
    return bits


class _FactGrounder:
    """Bit indices of a schema's fluent literals for one argument tuple, without building Atoms."""

    def __init__(self, schema: ActionSchema, fact_index: dict[tuple, int], fluents: frozenset[str]):
        params = [p.name for p in schema.parameters]
        constants: list[str] = []

        def template(atom: Atom) -> tuple[str, tuple[int, ...]]:
            picks = []
            for t in atom.args:
                if is_variable(t):
                    picks.append(params.index(t))
                else:
                    picks.append(len(params) + len(constants))
                    constants.append(t)
            return atom.predicate, tuple(picks)

        def templates(atoms) -> tuple:
            return tuple(template(a) for a in atoms if a.predicate in fluents)

        pre = schema.precondition
        self.parts = (templates(pre.positive), templates(pre.negative), templates(schema.add),
                      templates(schema.delete))
        self.constants = tuple(constants)
        self.index = fact_index

    def __call__(self, args: tuple[str, ...]) -> list[list[int]]:
        values = args + self.constants
        get, pick = self.index.get, values.__getitem__
        return [[i for i in (get((pred, *map(pick, picks))) for pred, picks in part) if i is not None]
                for part in self.parts]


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
    started = time.perf_counter()
    fluents = fluent_predicates(task)
    facts, bindings = reachable(task)
    fluent_facts = sorted(f for f in facts if f[0] in fluents)
    atoms = tuple(Atom(f[0], f[1:]) for f in fluent_facts)
    index = {atom: i for i, atom in enumerate(atoms)}
    static_atoms = frozenset(a for a in task.problem.init if a.predicate not in fluents)
    # Without action costs every action costs 1; with them, an action without a cost costs 0.
    default_cost = 0.0 if task.domain.has_action_costs else 1.0

    fact_index = {f: i for i, f in enumerate(fluent_facts)}
    rows = []
    for schema in task.domain.actions.values():
        ground = _FactGrounder(schema, fact_index, fluents)
        params = [p.name for p in schema.parameters]
        for args in bindings[schema.name]:
            pre, neg, add, delete = ground(args)
            if set(pre) & set(neg):
                continue  # requires an atom both true and false: never applicable
            cost = default_cost if schema.cost is None else _cost_of(schema, dict(zip(params, args)), task)
            rows.append((Step(schema.name, args), sorted(set(pre)), neg, add, delete, cost))
    rows.sort(key=lambda r: (r[0].name, r[0].args))

    pre_m, neg_m, add_m, del_m = [], [], [], []
    for _, pre, neg, add, delete, _ in rows:
        pre_m.append(_mask(pre))
        neg_m.append(_mask(neg))
        add_m.append(_mask(add))
        del_m.append(_mask(delete) & ~_mask(add))
    required_by: list[list[int]] = [[] for _ in atoms]
    for o, row in enumerate(rows):
        for i in row[1]:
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
    costs = tuple(r[5] for r in rows)
    steps = tuple(r[0] for r in rows)
    return CompiledTask(
        atoms=atoms, static_atoms=static_atoms, init=init, goal_pos=goal_pos, goal_neg=goal_neg,
        goal_reachable=reachable_goal, pre=tuple(pre_m), neg=tuple(neg_m), add=tuple(add_m),
        delete=tuple(del_m), cost=costs, steps=steps,
        pre_atoms=tuple(tuple(r[1]) for r in rows), add_atoms=tuple(tuple(sorted(set(r[3]))) for r in rows),
        required_by=tuple(tuple(r) for r in required_by), unit_cost=all(c == 1.0 for c in costs),
        stats={"grounding_s": time.perf_counter() - started, "operators": len(rows), "atoms": len(atoms)},
        _atom_index=index, _step_index={s: o for o, s in enumerate(steps)},
    )


def _ground_terms(pairs):
    """Goal (in)equalities: goals are ground, so terms are objects (variables never match)."""
    for x, y in pairs:
        if is_variable(x) or is_variable(y):
            raise SctError(f"goal compares a variable: (= {x} {y})")
        yield x, y

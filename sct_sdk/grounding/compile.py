"""``compile_task``: ground a lifted task once into a :class:`CompiledTask`."""

from __future__ import annotations

import gc
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from ..budget import check
from ..errors import SctError
from ..model import ActionSchema, Atom, Condition, Step, Task, is_variable
from .compiled import AxiomLayer, CompiledTask
from .normalize import GENERATED, NormalTask, normalize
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

    def masks(self, arg_rows: list[tuple[str, ...]], bit: list[int]) -> tuple[
            list[int], list[int], list[int], list[int], list[tuple[int, ...]], list[tuple[int, ...]]]:
        """For many argument tuples at once, column by column (one comprehension per literal):
        the masks of the positive and negative preconditions, adds and deletes, then per row
        the positive precondition and add indices, sorted (unreachable negatives and deletes
        are left out).  ``bit[i]`` is ``1 << i``: a mask of one atom is that shared int."""
        n = len(arg_rows)
        values = [a + self.constants for a in arg_rows] if self.constants else arg_rows
        bit = [*bit, 0]  # index -1 (an unreachable atom) is no bit

        def fold(templates, optional: bool) -> tuple[list[int], list[list[int]]]:
            out: list[int] | None = None
            cols = []
            for table, get in templates:
                check()
                if optional:
                    col = [table.get(get(v), -1) for v in values]
                else:
                    col = [table[get(v)] for v in values]
                out = [bit[i] for i in col] if out is None else [a | bit[i] for a, i in zip(out, col)]
                cols.append(col)
            return [0] * n if out is None else out, cols

        pre, pre_cols = fold(self.pre, False)
        add, add_cols = fold(self.add, False)
        return pre, fold(self.neg, True)[0], add, fold(self.delete, True)[0], _rows(pre_cols, n), _rows(add_cols, n)

    def __call__(self, args: tuple[str, ...]) -> tuple[list[int], list[int], list[int], list[int]]:
        """Fact indices of the positive and negative preconditions, adds and deletes;
        unreachable facts are left out."""
        values = args + self.constants
        pre = [table[get(values)] for table, get in self.pre]
        neg = [table[key] for table, get in self.neg if (key := get(values)) in table]
        add = [table[get(values)] for table, get in self.add]
        delete = [table[key] for table, get in self.delete if (key := get(values)) in table]
        return pre, neg, add, delete


def _rows(cols: list[list[int]], n: int) -> list[tuple[int, ...]]:
    """Per row, the sorted distinct values of the columns."""
    if len(cols) < 2:
        return [(i,) for i in cols[0]] if cols else [()] * n
    if len(cols) == 2:
        return [(a, b) if a < b else (b, a) if b < a else (a,) for a, b in zip(*cols)]
    return [tuple(sorted(set(row))) for row in zip(*cols)]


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


@dataclass(frozen=True)
class _Rules:
    """The STRIPS-shaped schemas that reachability grounds for an ADL task: each action (its
    literal precondition, its plain adds), each conditional effect (the action's precondition
    and the effect's condition, over the action's and the effect's parameters, adding what
    the effect adds) and each axiom (body -> head)."""

    actions: list[ActionSchema]
    #: (action index, effect index, schema)
    effects: list[tuple[int, int, ActionSchema]]
    axioms: list[ActionSchema]

    @classmethod
    def of(cls, normal: NormalTask) -> _Rules:
        actions, effects = [], []
        for i, act in enumerate(normal.actions):
            a, pre = act.schema, act.precondition
            actions.append(ActionSchema(a.name, a.parameters, pre, a.add, a.delete, a.cost))
            for k, e in enumerate(act.effects):
                cond = Condition(pre.positive + e.condition.positive, pre.negative + e.condition.negative,
                                 pre.equal + e.condition.equal, pre.not_equal + e.condition.not_equal)
                effects.append((i, k, ActionSchema(f"{a.name}{GENERATED}{k}", (*a.parameters, *e.parameters),
                                                   cond, e.add)))
        axioms = [ActionSchema(f"{GENERATED}axiom{j}", ax.parameters, ax.body, (ax.head,))
                  for j, ax in enumerate(normal.axioms)]
        return cls(actions, effects, axioms)

    @property
    def all(self) -> list[ActionSchema]:
        return [*self.actions, *(s for _, _, s in self.effects), *self.axioms]


def _compile(task: Task) -> CompiledTask:
    started = time.perf_counter()
    normal = normalize(task) if task.adl_features else None
    fluents = fluent_predicates(task)
    if normal is None:
        rules = _Rules(list(task.domain.actions.values()), [], [])
        facts, bindings = reachable(task)
        goal = task.problem.goal
    else:
        rules = _Rules.of(normal)
        fluents = fluents | frozenset(normal.strata)
        facts, bindings = reachable(task, rules.all, fluents)
        goal = normal.goal
    fluent_facts = sorted((p, args) for p, table in facts.items() if p in fluents for args in table)
    atoms = tuple(Atom(p, args) for p, args in fluent_facts)
    index = {atom: i for i, atom in enumerate(atoms)}
    fact_index: dict[str, dict] = {}  # per predicate: key_getter's key of the arguments -> index
    for i, (p, args) in enumerate(fluent_facts):
        fact_index.setdefault(p, {})[args[0] if len(args) == 1 else args] = i
    static_atoms = frozenset(a for a in task.problem.init if a.predicate not in fluents)
    # Without action costs every action costs 1; with them, an action without a cost costs 0.
    default_cost = 0.0 if task.domain.has_action_costs else 1.0

    # conditional effects per (action name, action arguments)
    effects_of: dict[tuple[str, tuple], list[tuple[int, int, int, int]]] = {}
    for i, k, schema in rules.effects:
        act = normal.actions[i]
        effect = act.effects[k]
        ground = _FactGrounder(ActionSchema(schema.name, schema.parameters, effect.condition, effect.add, effect.delete),
                               fact_index, fluents)
        n = len(act.schema.parameters)
        for row, args in enumerate(sorted(bindings[schema.name])):
            if not row & 255:
                check()
            pre, neg, add, delete = ground(args)
            if neg and not set(pre).isdisjoint(neg):
                continue
            effects_of.setdefault((act.schema.name, args[:n]), []).append(
                (_mask(pre), _mask(neg), _mask(add), _mask(delete)))

    bit = [1 << i for i in range(len(atoms))]
    steps, pre_atoms, add_atoms, costs, conditional = [], [], [], [], []
    pre_m, neg_m, add_m, del_m = [], [], [], []
    for schema in sorted(rules.actions, key=lambda s: s.name):
        check()
        ground = _FactGrounder(schema, fact_index, fluents)
        arg_rows = sorted(bindings[schema.name])
        pres, negs, adds, dels, pre_rows, add_rows = ground.masks(arg_rows, bit)
        if any(p & q for p, q in zip(pres, negs)):  # requires an atom both true and false: never applicable
            keep = [k for k, (p, q) in enumerate(zip(pres, negs)) if not p & q]
            arg_rows, pres, negs, adds, dels, pre_rows, add_rows = (
                [col[k] for k in keep] for col in (arg_rows, pres, negs, adds, dels, pre_rows, add_rows))
        name = schema.name
        steps += [Step(name, args) for args in arg_rows]
        if schema.cost is None:
            costs += [default_cost] * len(arg_rows)
        else:
            params = [p.name for p in schema.parameters]
            costs += [_cost_of(schema, dict(zip(params, args)), task) for args in arg_rows]
        pre_atoms += pre_rows
        add_atoms += add_rows
        pre_m += pres
        neg_m += negs
        add_m += adds
        del_m += [d & ~a for d, a in zip(dels, adds)]
        if normal is not None:
            conditional += [tuple(effects_of.get((name, args), ())) for args in arg_rows]
    required_by: list[list[int]] = [[] for _ in atoms]
    for o, pre in enumerate(pre_atoms):
        for i in pre:
            required_by[i].append(o)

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
    layers: tuple[AxiomLayer, ...] = ()
    derived_mask = 0
    if normal is not None:
        layers = _axiom_layers(normal, rules.axioms, bindings, fact_index, fluents)
        derived_mask = _mask(index[a] for a in atoms if a.predicate in normal.strata)
        if not any(conditional):
            conditional = []
    steps = tuple(steps)
    costs = tuple(costs)
    compiled = CompiledTask(
        atoms=atoms, static_atoms=static_atoms, init=init, goal_pos=goal_pos, goal_neg=goal_neg,
        goal_reachable=reachable_goal, pre=tuple(pre_m), neg=tuple(neg_m), add=tuple(add_m),
        delete=tuple(del_m), cost=costs, steps=steps, pre_atoms=tuple(pre_atoms), add_atoms=tuple(add_atoms),
        required_by=tuple(map(tuple, required_by)), unit_cost=all(c == 1.0 for c in costs),
        stats={"grounding_s": time.perf_counter() - started, "operators": len(steps), "atoms": len(atoms)},
        _atom_index=index, _step_index={s: o for o, s in enumerate(steps)},
        conditional=tuple(conditional), axiom_layers=layers, derived_mask=derived_mask,
    )
    if layers:
        object.__setattr__(compiled, "init", compiled.derive(init))
        compiled.stats["axioms"] = sum(len(layer.rules) for layer in layers)
    return compiled


def _axiom_layers(normal: NormalTask, schemas: list[ActionSchema], bindings, fact_index, fluents,
                  ) -> tuple[AxiomLayer, ...]:
    """The ground axioms per stratum, each stratum's rules ordered so that a rule comes after
    the rules of the predicates its body needs (then one pass suffices, unless they recurse)."""
    by_stratum: dict[int, list[tuple[int, str, tuple]]] = {}
    for schema, ax in zip(schemas, normal.axioms):
        ground = _FactGrounder(schema, fact_index, fluents)
        for row, args in enumerate(bindings[schema.name]):
            if not row & 255:
                check()
            pre, neg, add, _ = ground(args)
            if neg and not set(pre).isdisjoint(neg):
                continue
            by_stratum.setdefault(ax.stratum, []).append((_mask(pre), ax.head.predicate, (_mask(neg), _mask(add))))
    needs: dict[str, set[str]] = {}
    for ax in normal.axioms:
        needs.setdefault(ax.head.predicate, set()).update(
            a.predicate for a in ax.body.positive if normal.strata.get(a.predicate) == ax.stratum)
    layers = []
    for stratum in sorted(by_stratum):
        order, recursive = _topological(needs, {p for _, p, _ in by_stratum[stratum]})
        rank = {p: k for k, p in enumerate(order)}
        rules = sorted(by_stratum[stratum], key=lambda r: rank[r[1]])
        layers.append(AxiomLayer(tuple((body, neg, head) for body, _, (neg, head) in rules), recursive))
    return tuple(layers)


def _topological(needs: dict[str, set[str]], predicates: set[str]) -> tuple[list[str], bool]:
    """``predicates`` ordered so each comes after those it needs; True when some need each other."""
    order: list[str] = []
    state: dict[str, int] = {}
    recursive = False

    def visit(p: str) -> None:
        nonlocal recursive
        mark = state.get(p)
        if mark == 2:
            return
        if mark == 1:
            recursive = True
            return
        state[p] = 1
        for q in sorted(needs.get(p, ())):
            if q in predicates:
                visit(q)
        state[p] = 2
        order.append(p)

    for p in sorted(predicates):
        visit(p)
    return order, recursive


def _ground_terms(pairs):
    """Goal (in)equalities: goals are ground, so terms are objects (variables never match)."""
    for x, y in pairs:
        if is_variable(x) or is_variable(y):
            raise SctError(f"goal compares a variable: (= {x} {y})")
        yield x, y

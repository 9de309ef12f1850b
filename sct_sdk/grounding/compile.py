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
from .normalize import GENERATED, NormalAxiom, NormalTask, normalize
from .reachability import Getter, fluent_predicates, key_getter, reachable, tuple_getter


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
    the effect adds) and each axiom of a fluent derived predicate (body -> head)."""

    actions: list[ActionSchema]
    #: (action index, effect index, schema)
    effects: list[tuple[int, int, ActionSchema]]
    axioms: list[tuple[NormalAxiom, ActionSchema]]

    @classmethod
    def of(cls, normal: NormalTask, static: frozenset[str]) -> _Rules:
        actions, effects = [], []
        for i, act in enumerate(normal.actions):
            a, pre = act.schema, act.precondition
            actions.append(ActionSchema(a.name, a.parameters, pre, a.add, a.delete, a.cost))
            for k, e in enumerate(act.effects):
                cond = Condition(pre.positive + e.condition.positive, pre.negative + e.condition.negative,
                                 pre.equal + e.condition.equal, pre.not_equal + e.condition.not_equal)
                effects.append((i, k, ActionSchema(f"{a.name}{GENERATED}{k}", (*a.parameters, *e.parameters),
                                                   cond, e.add)))
        return cls(actions, effects, _axiom_schemas(normal, lambda p: p not in static))

    @property
    def all(self) -> list[ActionSchema]:
        return [*self.actions, *(s for _, _, s in self.effects), *(s for _, s in self.axioms)]


def _axiom_schemas(normal: NormalTask, keep) -> list[tuple[NormalAxiom, ActionSchema]]:
    """The axioms whose head predicate ``keep`` accepts, each with its schema for reachability."""
    return [(ax, ActionSchema(f"{GENERATED}axiom{j}", ax.parameters, ax.body, (ax.head,)))
            for j, ax in enumerate(normal.axioms) if keep(ax.head.predicate)]


def _static_predicates(normal: NormalTask, fluents: frozenset[str]) -> frozenset[str]:
    """The derived predicates whose rules use, transitively, only static predicates (no rule of
    them mentions a fluent, nor a derived predicate that does; no action changes them)."""
    changing: set[str] = set()
    grew = True
    while grew:
        grew = False
        for ax in normal.axioms:
            head = ax.head.predicate
            if head not in changing and any(a.predicate in fluents or a.predicate in changing
                                            for a in (*ax.body.positive, *ax.body.negative)):
                changing.add(head)
                grew = True
    return frozenset(normal.strata) - changing - fluents


def _static_derived_atoms(task: Task, normal: NormalTask, static: frozenset[str],
                          fluents: frozenset[str]) -> frozenset[Atom]:
    """The true atoms of the ``static`` derived predicates, exactly: their rules grounded by
    reachability over the static atoms (which over-approximates where they negate derived
    atoms) and evaluated layer by layer from no derived atom."""
    axioms = _axiom_schemas(normal, static.__contains__)
    if not axioms:
        return frozenset()
    facts, bindings = reachable(task, [s for _, s in axioms], fluents | static)
    ground, fact_index = _fact_index(facts, static)
    state = 0
    for layer in _axiom_layers(axioms, bindings, fact_index, static):
        state = layer.evaluate(state)
    return frozenset(Atom(p, args) for i, (p, args) in enumerate(ground) if state >> i & 1)


def _prune_generated(rules: _Rules, goal: Condition, facts: dict[str, dict], bindings: dict[str, list]) -> None:
    """Drop the generated derived atoms that nothing needs, and their rules (Fast Downward's
    relevance analysis of axioms): a generated atom is needed where a reachable operator's
    precondition, an effect's condition or the goal uses it, or a rule of a needed derived atom
    does (the domain's derived atoms are all kept)."""
    generated = {ax.head.predicate for ax, _ in rules.axioms if ax.head.predicate.startswith(GENERATED)}
    if not generated:
        return

    def literals(schema: ActionSchema, atoms) -> list[tuple[str, Getter]]:
        return [(a.predicate, _arguments(schema, a)) for a in atoms if a.predicate in generated]

    needed: set[tuple[str, tuple]] = set()
    todo: list[tuple[str, tuple]] = []

    def use(uses: list[tuple[str, Getter]], rows) -> None:
        for args in rows:
            for p, get in uses:
                fact = (p, get(args))
                if fact not in needed:
                    needed.add(fact)
                    todo.append(fact)

    for schema in (*rules.actions, *(s for _, _, s in rules.effects)):
        pre = schema.precondition
        use(literals(schema, pre.positive + pre.negative), bindings[schema.name])
    use(literals(ActionSchema("goal", ()), goal.positive + goal.negative), [()])
    producers: dict[tuple[str, tuple], list[tuple[list, tuple]]] = {}
    heads: dict[str, Getter] = {}
    for ax, schema in rules.axioms:
        uses = literals(schema, ax.body.positive + ax.body.negative)
        head = ax.head.predicate
        if head not in generated:
            use(uses, bindings[schema.name])
            continue
        heads[schema.name] = get = _arguments(schema, ax.head)
        for args in bindings[schema.name]:
            producers.setdefault((head, get(args)), []).append((uses, args))
    while todo:
        for uses, args in producers.get(todo.pop(), ()):
            use(uses, (args,))
    for p in generated:
        facts[p] = {args: None for args in facts.get(p, ()) if (p, args) in needed}
    for ax, schema in rules.axioms:
        if schema.name in heads:
            p, get = ax.head.predicate, heads[schema.name]
            bindings[schema.name] = [args for args in bindings[schema.name] if (p, get(args)) in needed]


def _arguments(schema: ActionSchema, atom: Atom) -> Getter:
    """The arguments of ``atom`` under a tuple of values of ``schema``'s parameters."""
    params = [p.name for p in schema.parameters]
    constants = tuple(t for t in atom.args if not is_variable(t))
    get = tuple_getter(tuple(params.index(t) if is_variable(t) else len(params) + constants.index(t)
                             for t in atom.args))
    return (lambda args: get(args + constants)) if constants else get


def _fact_index(facts: dict[str, dict], predicates: frozenset[str]) -> tuple[list[tuple[str, tuple]], dict]:
    """The reached facts of ``predicates``, sorted (bit ``i`` is the ``i``-th), and per predicate
    a table from key_getter's key of the arguments to the bit index."""
    ground = sorted((p, args) for p, table in facts.items() if p in predicates for args in table)
    index: dict[str, dict] = {}
    for i, (p, args) in enumerate(ground):
        index.setdefault(p, {})[args[0] if len(args) == 1 else args] = i
    return ground, index


def _compile(task: Task) -> CompiledTask:
    started = time.perf_counter()
    normal = normalize(task) if task.adl_features else None
    fluents = fluent_predicates(task)
    derived: frozenset[str] = frozenset()
    static_derived: frozenset[Atom] = frozenset()
    if normal is None:
        rules = _Rules(list(task.domain.actions.values()), [], [])
        facts, bindings = reachable(task)
        goal = task.problem.goal
    else:
        # derived predicates over static ones only are static too: evaluated here, once
        derived = frozenset(normal.strata)
        static = _static_predicates(normal, fluents)
        static_derived = _static_derived_atoms(task, normal, static, fluents)
        rules = _Rules.of(normal, static)
        fluents = fluents | (derived - static)
        facts, bindings = reachable(task, rules.all, fluents, static_derived)
        goal = normal.goal
        _prune_generated(rules, goal, facts, bindings)
    fluent_facts, fact_index = _fact_index(facts, fluents)
    atoms = tuple(Atom(p, args) for p, args in fluent_facts)
    index = {atom: i for i, atom in enumerate(atoms)}
    tracked = fluents | derived
    static_atoms = frozenset(a for a in task.problem.init if a.predicate not in tracked) | static_derived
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
        layers = _axiom_layers(rules.axioms, bindings, fact_index, fluents)
        derived_mask = _mask(index[a] for a in atoms if a.predicate in derived)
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
        static_derived=static_derived,
    )
    if layers:
        object.__setattr__(compiled, "init", compiled.derive(init))
        compiled.stats["axioms"] = sum(len(layer.rules) for layer in layers)
    if static_derived:
        compiled.stats["static_derived"] = len(static_derived)
    return compiled


def _axiom_layers(axioms: list[tuple[NormalAxiom, ActionSchema]], bindings, fact_index, fluents,
                  ) -> tuple[AxiomLayer, ...]:
    """The ground axioms in layers: per strongly connected component of the dependency graph
    of their head predicates (in an order where a component comes after those it uses), a
    recursive one alone in its layer, and each run of non-recursive ones in one layer, their
    rules in that order (then one pass suffices)."""
    heads = {ax.head.predicate for ax, _ in axioms}
    ground: dict[str, list[tuple[int, int, int]]] = {p: [] for p in heads}
    needs: dict[str, set[str]] = {p: set() for p in heads}
    for ax, schema in axioms:
        head = ax.head.predicate
        needs[head].update(a.predicate for a in (*ax.body.positive, *ax.body.negative) if a.predicate in heads)
        grounder = _FactGrounder(schema, fact_index, fluents)
        for row, args in enumerate(bindings[schema.name]):
            if not row & 255:
                check()
            pre, neg, add, _ = grounder(args)
            if neg and not set(pre).isdisjoint(neg):
                continue
            ground[head].append((_mask(pre), _mask(neg), _mask(add)))
    layers: list[AxiomLayer] = []
    run: list[tuple[int, int, int]] = []
    for component, recursive in _components(needs):
        rules = [r for p in component for r in ground[p]]
        if recursive and rules:
            if run:
                layers.append(AxiomLayer(tuple(run), False))
                run = []
            layers.append(AxiomLayer(tuple(rules), True))
        else:
            run += rules
    if run:
        layers.append(AxiomLayer(tuple(run), False))
    return tuple(layers)


def _components(needs: dict[str, set[str]]) -> list[tuple[list[str], bool]]:
    """The strongly connected components of the graph ``needs`` (Tarjan's algorithm, without
    recursion), each after the components it needs; True for one with a cycle."""
    number: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[tuple[list[str], bool]] = []

    def enter(p: str) -> tuple[str, Iterator[str]]:
        number[p] = low[p] = len(number)
        stack.append(p)
        on_stack.add(p)
        return p, iter(sorted(needs[p]))

    for root in sorted(needs):
        if root in number:
            continue
        work = [enter(root)]
        while work:
            p, todo = work[-1]
            for q in todo:
                if q not in number:
                    work.append(enter(q))
                    break
                if q in on_stack:  # in p's component
                    low[p] = min(low[p], number[q])
            else:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[p])
                if low[p] == number[p]:
                    k = stack.index(p)
                    component = stack[k:]
                    del stack[k:]
                    on_stack.difference_update(component)
                    out.append((sorted(component), len(component) > 1 or p in needs[p]))
    return out


def _ground_terms(pairs):
    """Goal (in)equalities: goals are ground, so terms are objects (variables never match)."""
    for x, y in pairs:
        if is_variable(x) or is_variable(y):
            raise SctError(f"goal compares a variable: (= {x} {y})")
        yield x, y

"""Normalise an ADL task to conjunctions of literals, conditional effects and layered axioms.

This is what Fast Downward's translator does before grounding, in the same spirit:

- a formula is put in negation normal form (``imply`` and negated compounds pushed inward);
- in a precondition, goal or effect condition, every conjunct that is not a literal becomes
  a fresh derived atom over the conjunct's free variables: ``(or a b)`` gets one rule per
  disjunct, ``(exists (?y) f)`` one rule with ``?y`` as a rule variable, ``(forall (?y) f)``
  the negation of a rule for ``(exists (?y) (not f))`` (so universal quantifiers are
  expanded over the typed objects when the rules are grounded);
- an existential quantifier at the top of an effect condition becomes a further parameter
  of the conditional effect (``when (exists (?y) f) e`` fires the same as
  ``forall (?y) (when f e)``), and so does one at the top of an axiom body;
- the domain's own ``:derived`` rules are normalised the same way, and every derived
  predicate is given a stratum: a rule may use a derived predicate negated only when that
  predicate is of a lower stratum (stratified negation; a negative cycle is an error).

The result is lifted and STRIPS-shaped: a grounder that understands conditional effects
and axioms grounds it like any STRIPS schema, and nothing is multiplied out.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import SctError
from ..formulas import nnf, substitute
from ..model import (
    ROOT_TYPE,
    ActionSchema,
    And,
    Atom,
    Condition,
    ConditionalEffect,
    Equals,
    Exists,
    Forall,
    Formula,
    Imply,
    Not,
    Or,
    Parameter,
    Task,
    TypeRef,
    is_variable,
)

#: Generated derived predicates are named ``<prefix><n>``: ``@`` is in no PDDL name.
GENERATED = "@"


@dataclass(frozen=True)
class NormalEffect:
    """A conditional effect whose condition is a conjunction of literals."""

    parameters: tuple[Parameter, ...]
    condition: Condition
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]


@dataclass(frozen=True)
class NormalAction:
    """An action with a literal precondition (derived atoms allowed) and conditional effects."""

    schema: ActionSchema  # the original schema (name, parameters, cost)
    precondition: Condition
    effects: tuple[NormalEffect, ...]


@dataclass(frozen=True)
class NormalAxiom:
    """A rule ``head :- body`` with a literal body; ``parameters`` type every variable in it."""

    head: Atom
    parameters: tuple[Parameter, ...]
    body: Condition
    stratum: int = 0


@dataclass(frozen=True)
class NormalTask:
    """A task normalised for grounding (see the module docstring)."""

    task: Task
    actions: tuple[NormalAction, ...]
    axioms: tuple[NormalAxiom, ...]
    goal: Condition
    #: derived predicates (the domain's and the generated ones) with their strata
    strata: dict[str, int] = field(default_factory=dict)

    @property
    def is_strips(self) -> bool:
        return not self.axioms and not any(a.effects for a in self.actions)


# --- variables ----------------------------------------------------------------------------------
def free_variables(f: Formula) -> set[str]:
    """The variables of ``f`` that no quantifier in it binds."""
    if isinstance(f, Atom):
        return {t for t in f.args if is_variable(t)}
    if isinstance(f, Equals):
        return {t for t in (f.left, f.right) if is_variable(t)}
    if isinstance(f, Not):
        return free_variables(f.part)
    if isinstance(f, Imply):
        return free_variables(f.condition) | free_variables(f.then)
    if isinstance(f, (And, Or)):
        return set().union(*map(free_variables, f.parts)) if f.parts else set()
    return free_variables(f.body) - {p.name for p in f.parameters}


# --- the normaliser ---------------------------------------------------------------------------
class _Normaliser:
    def __init__(self, task: Task):
        self.task = task
        self.rules: list[tuple[Atom, tuple[Parameter, ...], Condition]] = []
        self.fresh = 0

    def _new_variable(self, name: str) -> str:
        self.fresh += 1
        return f"{name}{GENERATED}{self.fresh}"

    def _new_predicate(self, kind: str) -> str:
        self.fresh += 1
        return f"{GENERATED}{kind}{self.fresh}"

    def literals(self, f: Formula, types: dict[str, TypeRef], local: list[Parameter] | None) -> Condition:
        """A conjunction of literals equivalent to the NNF formula ``f`` over ``types``' variables.

        With ``local`` (a rule body or an effect condition), a top-level ``exists`` adds its
        variables there; elsewhere it becomes a derived atom.
        """
        pos: list[Atom] = []
        neg: list[Atom] = []
        eq: list[tuple[str, str]] = []
        neq: list[tuple[str, str]] = []

        def walk(g: Formula, scope: dict[str, TypeRef]) -> None:
            if isinstance(g, And):
                for part in g.parts:
                    walk(part, scope)
            elif isinstance(g, Atom):
                pos.append(g)
            elif isinstance(g, Equals):
                eq.append((g.left, g.right))
            elif isinstance(g, Not) and isinstance(g.part, Atom):
                neg.append(g.part)
            elif isinstance(g, Not) and isinstance(g.part, Equals):
                neq.append((g.part.left, g.part.right))
            elif isinstance(g, Exists) and local is not None:
                renames = {p.name: self._new_variable(p.name) for p in g.parameters}
                for p in g.parameters:
                    local.append(Parameter(renames[p.name], p.type))
                    scope = {**scope, renames[p.name]: p.type}
                walk(substitute(g.body, renames), scope)
            elif isinstance(g, Or) and not g.parts:
                pos.append(Atom(self._false_predicate()))
            else:
                atom, negated = self._derived_for(g, scope)
                (neg if negated else pos).append(atom)

        walk(f, dict(types))
        return Condition(tuple(pos), tuple(neg), tuple(eq), tuple(neq))

    def _false_predicate(self) -> str:
        """A derived predicate with no rule: never true (the empty disjunction)."""
        return f"{GENERATED}false"

    def _derived_for(self, g: Formula, scope: dict[str, TypeRef]) -> tuple[Atom, bool]:
        """A fresh derived atom standing for ``g`` (or for its negation: the flag)."""
        free = sorted(free_variables(g))
        head_params = tuple(Parameter(v, scope.get(v, ROOT_TYPE)) for v in free)
        if isinstance(g, Forall):  # forall x. f  ==  not exists x. not f
            atom = self._rule_set(Exists(g.parameters, nnf(g.body, True)), head_params, "forall")
            return atom, True
        return self._rule_set(g, head_params, "or" if isinstance(g, Or) else "exists"), False

    def _rule_set(self, g: Formula, head_params: tuple[Parameter, ...], kind: str) -> Atom:
        head = Atom(self._new_predicate(kind), tuple(p.name for p in head_params))
        for disjunct in g.parts if isinstance(g, Or) else (g,):
            self.rule(head, head_params, disjunct)
        return head

    def rule(self, head: Atom, head_params: tuple[Parameter, ...], body: Formula) -> None:
        """Add ``head :- body`` (``body`` in NNF), its exists-variables as rule variables."""
        local: list[Parameter] = []
        cond = self.literals(body, {p.name: p.type for p in head_params}, local)
        self.rules.append((head, (*head_params, *local), cond))

    def effect(self, action: ActionSchema, e: ConditionalEffect) -> NormalEffect:
        types = {p.name: p.type for p in (*action.parameters, *e.parameters)}
        local: list[Parameter] = []
        cond = self.literals(nnf(e.condition.formula()), types, local) if e.condition else Condition()
        return NormalEffect((*e.parameters, *local), cond, e.add, e.delete)

    def action(self, a: ActionSchema) -> NormalAction:
        pre = a.precondition
        if pre.formulas:
            types = {p.name: p.type for p in a.parameters}
            extra = self.literals(nnf(And(pre.formulas)), types, None)
            pre = _join(pre, extra)
        return NormalAction(a, pre, tuple(self.effect(a, e) for e in a.conditional))


def _join(a: Condition, b: Condition) -> Condition:
    return Condition(a.positive + b.positive, a.negative + b.negative, a.equal + b.equal, a.not_equal + b.not_equal)


def _strata(rules: list[tuple[Atom, tuple[Parameter, ...], Condition]], derived: set[str]) -> dict[str, int]:
    """The stratum of each derived predicate, or an error naming a cycle through negation."""
    stratum = {p: 0 for p in derived}
    for _ in range(len(derived) + 1):
        changed = False
        for head, _params, body in rules:
            need = stratum[head.predicate]
            for a in body.positive:
                if a.predicate in derived:
                    need = max(need, stratum[a.predicate])
            for a in body.negative:
                if a.predicate in derived:
                    need = max(need, stratum[a.predicate] + 1)
            if need > stratum[head.predicate]:
                if need > len(derived):
                    raise SctError(f"derived predicate '{head.predicate}' depends on its own negation "
                                   "(the axioms are not stratified)")
                stratum[head.predicate] = need
                changed = True
        if not changed:
            return stratum
    cycle = max(stratum, key=stratum.__getitem__)
    raise SctError(f"derived predicate '{cycle}' depends on its own negation (the axioms are not stratified)")


def normalize(task: Task) -> NormalTask:
    """``task`` with literal conditions, conditional effects and stratified axioms."""
    n = _Normaliser(task)
    for ax in task.domain.axioms:
        n.rule(ax.head, ax.parameters, nnf(ax.body.formula()) if ax.body else And(()))
    actions = tuple(n.action(a) for a in sorted(task.domain.actions.values(), key=lambda s: s.name))
    goal = task.problem.goal
    if goal.formulas:
        goal = _join(goal, n.literals(nnf(And(goal.formulas)), {}, None))
    derived = {h.predicate for h, _, _ in n.rules} | set(task.domain.derived)
    used = {a.predicate for _, _, body in n.rules for a in (*body.positive, *body.negative)}
    used |= {a.predicate for act in actions for a in (*act.precondition.positive, *act.precondition.negative)}
    used |= {a.predicate for a in (*goal.positive, *goal.negative)}
    derived |= {p for p in used if p.startswith(GENERATED)}  # e.g. @false: a rule-less derived predicate
    strata = _strata(n.rules, derived)
    axioms = tuple(NormalAxiom(h, params, body, strata[h.predicate]) for h, params, body in n.rules)
    return NormalTask(task, actions, axioms, goal, strata)


__all__ = ["GENERATED", "NormalAction", "NormalAxiom", "NormalEffect", "NormalTask", "free_variables",
           "normalize"]

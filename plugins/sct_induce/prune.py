"""Hill-climbing pruning: remove domain components nothing depends on, one at a time.

Candidates, in this order (each list in declaration order): every predicate (removed from
the declaration, every precondition and every effect), every action, every precondition
literal of every action, every effect literal of every action.  ADL adds: precondition
formulas (each conjunct that is not a literal, after the literals of its action), the
literals of conditional effects and of their conditions (after the plain effect literals of
their action), and each derived-predicate rule (last).  A predicate that occurs in a formula
(of a precondition, of a conditional effect's condition) or in the body of a derived-predicate
rule is used: it is no removal candidate (a formula cannot lose an atom and keep its meaning);
removing a derived predicate removes its rules too.  A removal is accepted when the smaller
domain

1. still parses (it is written and read back),
2. still replays every demonstration,
3. behaves as the current domain on every test problem (``behaviour.compare_behaviour``:
   the same successor states in every reachable state, on the remaining predicates), and
4. still solves every test problem whose reachable states were too many to compare all.

Without condition 3 nothing keeps a precondition: removing one never breaks a replay or a
plan, so every precondition would go.  A pass tries each candidate once (skipping those
already rejected in the pass); passes repeat until one accepts nothing.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable, Iterator

from sct_sdk.errors import SctError
from sct_sdk.formulas import subformulas
from sct_sdk.model import (
    ActionSchema,
    Atom,
    Condition,
    ConditionalEffect,
    Domain,
    Formula,
)

from .behaviour import compare_behaviour
from .checks import DomainChecker
from .demos import TestProblem
from .problems import Mismatch

if TYPE_CHECKING:
    from sct_sdk.host import Sct


@dataclass(frozen=True)
class Removal:
    """One candidate removal: what it removes and the domain without it."""

    #: "predicate", "action", "precondition" or "effect"; (ADL) "effect-condition" or "axiom"
    kind: str
    action: str | None
    literal: str  # the predicate or action name, or the literal in PDDL syntax
    apply: Callable[[Domain], Domain]

    @property
    def key(self) -> tuple[str, str | None, str]:
        return self.kind, self.action, self.literal

    def to_dict(self) -> dict:
        return {"kind": self.kind, "action": self.action, "literal": self.literal}


@dataclass
class PruneLog:
    """What pruning did: accepted removals, rejections with reasons, passes."""

    #: the test problems every removal was checked on.
    problems: list[str] = dataclasses.field(default_factory=list)
    removals: list[dict] = dataclasses.field(default_factory=list)
    rejected: list[dict] = dataclasses.field(default_factory=list)
    passes: int = 0
    partial: list[str] = dataclasses.field(default_factory=list)  # problems compared only in part
    skipped: str | None = None

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)


def candidates(domain: Domain) -> Iterator[Removal]:
    """Every single removal from ``domain``, in the deterministic order above."""
    used = formula_predicates(domain)
    for name in domain.predicates:
        if name not in used:
            yield Removal("predicate", None, name, lambda d, p=name: _without_predicate(d, p))
    for name in domain.actions:
        yield Removal("action", None, name,
                      lambda d, a=name: dataclasses.replace(d, actions={k: v for k, v in d.actions.items() if k != a}))
    for name, schema in domain.actions.items():
        pre = schema.precondition
        for field_name in ("positive", "negative", "equal", "not_equal", "formulas"):
            for i in range(len(getattr(pre, field_name))):
                literal = _precondition_literal(field_name, getattr(pre, field_name)[i])
                yield Removal("precondition", name, literal,
                              lambda d, a=name, f=field_name, i=i: _edit_action(d, a, _drop_precondition(f, i)))
    for name, schema in domain.actions.items():
        for field_name in ("add", "delete"):
            for i, atom in enumerate(getattr(schema, field_name)):
                literal = str(atom) if field_name == "add" else f"(not {atom})"
                yield Removal("effect", name, literal,
                              lambda d, a=name, f=field_name, i=i: _edit_action(d, a, _drop_effect(f, i)))
        for k, effect in enumerate(schema.conditional):
            for field_name in ("add", "delete"):
                for i, atom in enumerate(getattr(effect, field_name)):
                    literal = (str(atom) if field_name == "add" else f"(not {atom})") + f" of {effect}"
                    yield Removal("effect", name, literal, lambda d, a=name, k=k, f=field_name, i=i: _edit_action(
                        d, a, _edit_conditional(k, lambda e, f=f, i=i: _drop_from(e, f, i))))
            condition = effect.condition
            for field_name in ("positive", "negative", "equal", "not_equal", "formulas"):
                for i, item in enumerate(getattr(condition, field_name)):
                    literal = _precondition_literal(field_name, item) + f" of {effect}"
                    yield Removal("effect-condition", name, literal, lambda d, a=name, k=k, f=field_name, i=i: _edit_action(
                        d, a, _edit_conditional(k, lambda e, f=f, i=i: dataclasses.replace(
                            e, condition=_drop_from(e.condition, f, i)))))
    for i, axiom in enumerate(domain.axioms):
        yield Removal("axiom", None, str(axiom),
                      lambda d, i=i: dataclasses.replace(d, axioms=d.axioms[:i] + d.axioms[i + 1:]))


def formula_predicates(domain: Domain) -> frozenset[str]:
    """The predicates that occur in a formula of ``domain``: a precondition's or a conditional
    effect condition's non-literal conjuncts, and every derived-predicate rule's body."""
    out: set[str] = set()
    for schema in domain.actions.values():
        for f in schema.precondition.formulas:
            out.update(_predicates_of(f))
        for effect in schema.conditional:
            for f in effect.condition.formulas:
                out.update(_predicates_of(f))
    for axiom in domain.axioms:
        for f in axiom.body.conjuncts():
            out.update(_predicates_of(f))
    return frozenset(out)


def _predicates_of(f: Formula) -> Iterator[str]:
    return (g.predicate for g in subformulas(f) if isinstance(g, Atom))


class Pruner:
    """Greedy hill-climbing over single removals, checked against the induction input."""

    def __init__(self, sct: "Sct", checker: DomainChecker, problems: tuple[TestProblem, ...], max_states: int = 2000):
        self.sct = sct
        self.checker = checker
        self.problems = problems
        self.max_states = max_states

    def prune(self, domain: Domain) -> tuple[Domain, PruneLog]:
        log = PruneLog(problems=[p.name for p in self.problems])
        if not self.problems:
            log.skipped = "no demonstrations or problems to check removals against"
            return domain, log
        while True:
            log.passes += 1
            rejected: set[tuple] = set()
            accepted_in_pass = False
            while True:
                removal = next((r for r in candidates(domain) if r.key not in rejected), None)
                if removal is None:
                    break
                smaller, reason = self._try(domain, removal, log)
                if smaller is None:
                    rejected.add(removal.key)
                    log.rejected.append({**removal.to_dict(), "pass": log.passes, "reason": reason})
                else:
                    domain = smaller
                    accepted_in_pass = True
                    log.removals.append({**removal.to_dict(), "pass": log.passes})
            if not accepted_in_pass:
                return domain, log

    def _try(self, domain: Domain, removal: Removal, log: PruneLog) -> tuple[Domain | None, str]:
        """The smaller domain when the removal is accepted, else ``None`` and why not."""
        try:
            smaller = self.sct.parse_domain(self.sct.write_domain(removal.apply(domain)), "<pruned>")
        except SctError as exc:
            return None, f"does not parse: {exc}"
        for demo in self.checker.source.demonstrations:
            error = self.checker.replay(smaller, demo)
            if error is not None:
                return None, error.message
        for spec in self.problems:
            try:
                reference = self.checker.problem(domain, spec)
                candidate = self.checker.problem(smaller, spec)
                comparison = compare_behaviour(reference, candidate, self.max_states)
            except (Mismatch, SctError) as exc:
                return None, f"problem '{spec.name}': {exc}"
            if not comparison.same:
                return None, f"changes the behaviour on '{spec.name}': {comparison.difference}"
            if not comparison.complete:
                if spec.name not in log.partial:
                    log.partial.append(spec.name)
                error = self.checker.solve(smaller, spec)
                if error is not None:
                    return None, error.message
        return smaller, ""


def _without_predicate(domain: Domain, predicate: str) -> Domain:
    def keep(atoms: tuple[Atom, ...]) -> tuple[Atom, ...]:
        return tuple(a for a in atoms if a.predicate != predicate)

    def literals(condition: Condition) -> Condition:
        return dataclasses.replace(condition, positive=keep(condition.positive), negative=keep(condition.negative))

    def edit(schema: ActionSchema) -> ActionSchema:
        conditional = tuple(
            dataclasses.replace(e, condition=literals(e.condition), add=keep(e.add), delete=keep(e.delete))
            for e in schema.conditional)
        return dataclasses.replace(
            schema, precondition=literals(schema.precondition), add=keep(schema.add), delete=keep(schema.delete),
            conditional=tuple(e for e in conditional if e.add or e.delete))

    return dataclasses.replace(
        domain, predicates={k: v for k, v in domain.predicates.items() if k != predicate},
        actions={k: edit(v) for k, v in domain.actions.items()},
        axioms=tuple(a for a in domain.axioms if a.head.predicate != predicate))


def _edit_action(domain: Domain, action: str, edit: Callable[[ActionSchema], ActionSchema]) -> Domain:
    return dataclasses.replace(domain, actions={k: edit(v) if k == action else v for k, v in domain.actions.items()})


def _drop_precondition(field_name: str, index: int) -> Callable[[ActionSchema], ActionSchema]:
    def edit(schema: ActionSchema) -> ActionSchema:
        pre: Condition = schema.precondition
        items = getattr(pre, field_name)
        return dataclasses.replace(
            schema, precondition=dataclasses.replace(pre, **{field_name: items[:index] + items[index + 1:]}))
    return edit


def _drop_from(holder, field_name: str, index: int):
    items = getattr(holder, field_name)
    return dataclasses.replace(holder, **{field_name: items[:index] + items[index + 1:]})


def _edit_conditional(k: int, edit: Callable[[ConditionalEffect], ConditionalEffect]
                      ) -> Callable[[ActionSchema], ActionSchema]:
    """Edit the ``k``-th conditional effect; one left without effects is dropped."""
    def apply(schema: ActionSchema) -> ActionSchema:
        effect = edit(schema.conditional[k])
        kept = (effect,) if effect.add or effect.delete else ()
        return dataclasses.replace(schema, conditional=schema.conditional[:k] + kept + schema.conditional[k + 1:])
    return apply


def _drop_effect(field_name: str, index: int) -> Callable[[ActionSchema], ActionSchema]:
    def edit(schema: ActionSchema) -> ActionSchema:
        items = getattr(schema, field_name)
        return dataclasses.replace(schema, **{field_name: items[:index] + items[index + 1:]})
    return edit


def _precondition_literal(field_name: str, item) -> str:
    if field_name == "formulas":
        return str(item)
    if field_name == "positive":
        return str(item)
    if field_name == "negative":
        return f"(not {item})"
    x, y = item
    return f"(= {x} {y})" if field_name == "equal" else f"(not (= {x} {y}))"

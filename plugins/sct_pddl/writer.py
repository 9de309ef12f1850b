"""Write the sct data model back to PDDL that tarski and Fast Downward read.

A ``Spelling`` (optional) says how types and objects are written; by default names as they
are and a tuple type as ``(either ...)``.  The tarski check passes its own, since tarski has
no ``either`` and wants distinct names for types, objects and predicates.

ADL is written as read: a condition as the conjunction of its literals and its ``formulas``
(each as its structure, with the spelling's names), a ``ConditionalEffect`` as
``(forall (?v - t ...) (when <condition> <literals>))`` (without the ``forall`` when it has no
variables, without the ``when`` when its condition is empty), an ``Axiom`` as
``(:derived (p ?x - t ...) <condition>)`` after the declarations; the requirements are those
the constructs need (``requirements.needed``) joined with those the domain states.  Reading
what is written gives the same ``Domain`` and ``Problem``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

from sct_sdk.model import (
    ActionSchema,
    And,
    Atom,
    Axiom,
    Condition,
    ConditionalEffect,
    Domain,
    Equals,
    Exists,
    Forall,
    Formula,
    Imply,
    Not,
    Or,
    Parameter,
    Problem,
    TypeRef,
)

from . import requirements as _requirements


def pddl_type(t: TypeRef) -> str:
    """A type name, or ``(either t1 t2 ...)`` for a tuple."""
    return t if isinstance(t, str) else "(either " + " ".join(t) + ")"


@dataclass(frozen=True)
class Spelling:
    """How the output spells types (``type_text``) and objects (``objects``: renames)."""

    type_text: Callable[[TypeRef], str] = pddl_type
    objects: Mapping[str, str] = field(default_factory=dict)

    def atom(self, a: Atom) -> str:
        if not self.objects:
            return str(a)
        return "(" + " ".join((a.predicate, *(self.objects.get(x, x) for x in a.args))) + ")"

    def term(self, name: str) -> str:
        return self.objects.get(name, name)


PLAIN = Spelling()


def _params(params: tuple[Parameter, ...], typed: bool, sp: Spelling) -> str:
    return " ".join(f"{p.name} - {sp.type_text(p.type)}" if typed else p.name for p in params)


def _application(name: str, params: tuple[Parameter, ...], typed: bool, sp: Spelling) -> str:
    return "(" + " ".join((name, _params(params, typed, sp))).rstrip() + ")"


def _conjunction(parts: list[str], indent: str) -> str:
    if not parts:
        return "(and)"
    if len(parts) == 1:
        return parts[0]
    return "(and " + f"\n{indent}     ".join(parts) + ")"


def formula(f: Formula, sp: Spelling | None = None, typed: bool = True) -> str:
    """PDDL text for a formula (quantified variables typed when ``typed``)."""
    sp = PLAIN if sp is None else sp
    if isinstance(f, Atom):
        return sp.atom(f)
    if isinstance(f, Equals):
        return f"(= {sp.term(f.left)} {sp.term(f.right)})"
    if isinstance(f, Not):
        return f"(not {formula(f.part, sp, typed)})"
    if isinstance(f, (And, Or)):
        word = "and" if isinstance(f, And) else "or"
        return "(" + " ".join((word, *(formula(p, sp, typed) for p in f.parts))) + ")"
    if isinstance(f, Imply):
        return f"(imply {formula(f.condition, sp, typed)} {formula(f.then, sp, typed)})"
    if isinstance(f, (Exists, Forall)):
        word = "exists" if isinstance(f, Exists) else "forall"
        return f"({word} ({_params(f.parameters, typed, sp)}) {formula(f.body, sp, typed)})"
    raise TypeError(f"not a formula: {f!r}")


def _literals(c: Condition, sp: Spelling, typed: bool = True) -> list[str]:
    """The conjuncts of ``c``: positive and negative atoms, (in)equalities, then the formulas."""
    out = [sp.atom(a) for a in c.positive]
    out += [f"(not {sp.atom(a)})" for a in c.negative]
    out += [f"(= {sp.term(x)} {sp.term(y)})" for x, y in c.equal]
    out += [f"(not (= {sp.term(x)} {sp.term(y)}))" for x, y in c.not_equal]
    out += [formula(f, sp, typed) for f in c.formulas]
    return out


def _conditional(ce: ConditionalEffect, typed: bool, sp: Spelling) -> str:
    literals = [sp.atom(a) for a in ce.add] + [f"(not {sp.atom(a)})" for a in ce.delete]
    body = literals[0] if len(literals) == 1 else "(and " + " ".join(literals) + ")" if literals else "(and)"
    if ce.condition:
        parts = _literals(ce.condition, sp, typed)
        body = f"(when {parts[0] if len(parts) == 1 else '(and ' + ' '.join(parts) + ')'} {body})"
    return f"(forall ({_params(ce.parameters, typed, sp)}) {body})" if ce.parameters else body


def _axiom(axiom: Axiom, typed: bool, sp: Spelling) -> str:
    head = _application(axiom.head.predicate, axiom.parameters, typed, sp)
    return f"  (:derived {head}\n     {_conjunction(_literals(axiom.body, sp, typed), '     ')})"


def _typed_names(names: Mapping[str, str], typed: bool, sp: Spelling) -> str:
    if not typed:
        return " ".join(sp.term(n) for n in names)
    by_type: dict[str, list[str]] = {}
    for name, t in names.items():
        by_type.setdefault(t, []).append(sp.term(name))
    return "\n    ".join(" ".join(ns) + f" - {sp.type_text(t)}" for t, ns in by_type.items())


def _number(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def _action(action: ActionSchema, typed: bool, sp: Spelling) -> str:
    effects = [sp.atom(a) for a in action.add] + [f"(not {sp.atom(a)})" for a in action.delete]
    effects += [_conditional(ce, typed, sp) for ce in action.conditional]
    if action.cost is not None:
        cost = sp.atom(action.cost) if isinstance(action.cost, Atom) else _number(action.cost)
        effects.append(f"(increase (total-cost) {cost})")
    return (
        f"  (:action {action.name}\n"
        f"   :parameters ({_params(action.parameters, typed, sp)})\n"
        f"   :precondition {_conjunction(_literals(action.precondition, sp, typed), '   ')}\n"
        f"   :effect {_conjunction(effects, '   ')})"
    )


def requirements(domain: Domain) -> list[str]:
    """The requirements the domain's constructs need, joined with those it states."""
    return sorted({*_requirements.needed(domain), *domain.requirements})


def _typed(domain: Domain) -> bool:
    return ":typing" in _requirements.needed(domain)


def _functions(domain: Domain, typed: bool, sp: Spelling) -> list[str]:
    functions = [_application(f.name, f.parameters, typed, sp) for f in domain.functions.values()]
    if domain.has_action_costs and "total-cost" not in domain.functions:
        functions.insert(0, "(total-cost)")
    return [f"{f} - number" for f in functions]


def write_domain(domain: Domain, spelling: Spelling = PLAIN) -> str:
    """PDDL text for ``domain``."""
    sp = spelling
    typed = _typed(domain)
    out = [f"(define (domain {domain.name})", f"  (:requirements {' '.join(requirements(domain))})"]
    if typed:
        ordered = sorted((t for t, parent in domain.types.items() if parent), key=lambda t: len(domain.ancestors(t)))
        types = [f"{sp.type_text(t)} - {sp.type_text(domain.types[t])}" for t in ordered]  # parents first
        out.append("  (:types " + " ".join(types) + ")")
    if domain.constants:
        out.append(f"  (:constants {_typed_names(domain.constants, typed, sp)})")
    preds = [_application(p.name, p.parameters, typed, sp) for p in domain.predicates.values()]
    out.append("  (:predicates " + "\n    ".join(preds) + ")")
    functions = _functions(domain, typed, sp)
    if functions:
        out.append("  (:functions " + "\n    ".join(functions) + ")")
    out += [_axiom(a, typed, sp) for a in domain.axioms]
    out += [_action(a, typed, sp) for a in domain.actions.values()]
    return "\n".join(out) + ")\n"


def write_problem(problem: Problem, domain: Domain, spelling: Spelling = PLAIN) -> str:
    """PDDL text for ``problem`` (a problem of ``domain``)."""
    sp = spelling
    typed = _typed(domain)
    init = [sp.atom(a) for a in sorted(problem.init)]
    init += [f"(= {sp.atom(fn)} {_number(v)})" for fn, v in problem.function_values.items()]
    if domain.has_action_costs and Atom("total-cost") not in problem.function_values:
        init.append("(= (total-cost) 0)")
    out = [f"(define (problem {problem.name}) (:domain {problem.domain_name})"]
    if problem.objects:
        out.append(f"  (:objects {_typed_names(problem.objects, typed, sp)})")
    out += [
        "  (:init " + "\n    ".join(init) + ")",
        f"  (:goal {_conjunction(_literals(problem.goal, sp, typed), '  ')})",
    ]
    if problem.metric:
        out.append(f"  (:metric {problem.metric[0]} {problem.metric[1]})")
    return "\n".join(out) + ")\n"


__all__ = ["write_domain", "write_problem", "requirements", "formula", "Spelling", "pddl_type"]

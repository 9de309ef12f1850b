"""Write the sct data model back to PDDL that tarski and Fast Downward read.

A ``Spelling`` (optional) says how types and objects are written; by default names as they
are and a tuple type as ``(either ...)``.  The tarski check passes its own, since tarski has
no ``either`` and wants distinct names for types, objects and predicates.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Mapping

from sct_sdk.model import ROOT_TYPE, ActionSchema, Atom, Condition, Domain, Parameter, Problem, TypeRef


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


def _literals(c: Condition, sp: Spelling) -> list[str]:
    out = [sp.atom(a) for a in c.positive]
    out += [f"(not {sp.atom(a)})" for a in c.negative]
    out += [f"(= {sp.term(x)} {sp.term(y)})" for x, y in c.equal]
    out += [f"(not (= {sp.term(x)} {sp.term(y)}))" for x, y in c.not_equal]
    return out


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
    if action.cost is not None:
        cost = sp.atom(action.cost) if isinstance(action.cost, Atom) else _number(action.cost)
        effects.append(f"(increase (total-cost) {cost})")
    return (
        f"  (:action {action.name}\n"
        f"   :parameters ({_params(action.parameters, typed, sp)})\n"
        f"   :precondition {_conjunction(_literals(action.precondition, sp), '   ')}\n"
        f"   :effect {_conjunction(effects, '   ')})"
    )


def requirements(domain: Domain) -> list[str]:
    """The requirements the domain's constructs need, joined with those it states."""
    reqs = {":strips", *domain.requirements}
    if _typed(domain):
        reqs.add(":typing")
    acts = domain.actions.values()
    if any(a.precondition.negative for a in acts):
        reqs.add(":negative-preconditions")
    if any(a.precondition.equal or a.precondition.not_equal for a in acts):
        reqs.add(":equality")
    if domain.has_action_costs or domain.functions:
        reqs.add(":action-costs")
    return sorted(reqs)


def _typed(domain: Domain) -> bool:
    if any(t != ROOT_TYPE for t in domain.types):
        return True
    params = [p for d in domain.predicates.values() for p in d.parameters]
    params += [p for a in domain.actions.values() for p in a.parameters]
    return any(p.type != ROOT_TYPE for p in params)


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
        f"  (:goal {_conjunction(_literals(problem.goal, sp), '  ')})",
    ]
    if problem.metric:
        out.append(f"  (:metric {problem.metric[0]} {problem.metric[1]})")
    return "\n".join(out) + ")\n"


__all__ = ["write_domain", "write_problem", "requirements", "Spelling", "pddl_type"]

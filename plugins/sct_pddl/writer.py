"""Write the sct data model back to PDDL that tarski and Fast Downward read."""

from __future__ import annotations

from sct_sdk.model import ROOT_TYPE, ActionSchema, Atom, Domain, Parameter, Problem, TypeRef


def _type(t: TypeRef) -> str:
    return t if isinstance(t, str) else "(either " + " ".join(t) + ")"


def _params(params: tuple[Parameter, ...], typed: bool) -> str:
    return " ".join(f"{p.name} - {_type(p.type)}" if typed else p.name for p in params)


def _conjunction(parts: list[str], indent: str) -> str:
    if not parts:
        return "(and)"
    if len(parts) == 1:
        return parts[0]
    return "(and " + f"\n{indent}     ".join(parts) + ")"


def _typed_names(names: dict[str, str], typed: bool) -> str:
    if not typed:
        return " ".join(names)
    by_type: dict[str, list[str]] = {}
    for name, t in names.items():
        by_type.setdefault(t, []).append(name)
    return "\n    ".join(" ".join(ns) + f" - {t}" for t, ns in by_type.items())


def _cost_expr(cost: float | Atom) -> str:
    if isinstance(cost, Atom):
        return str(cost)
    return str(int(cost)) if float(cost).is_integer() else repr(float(cost))


def _action(action: ActionSchema, typed: bool) -> str:
    effects = [str(a) for a in action.add] + [f"(not {a})" for a in action.delete]
    if action.cost is not None:
        effects.append(f"(increase (total-cost) {_cost_expr(action.cost)})")
    return (
        f"  (:action {action.name}\n"
        f"   :parameters ({_params(action.parameters, typed)})\n"
        f"   :precondition {_conjunction(action.precondition.literals(), '   ')}\n"
        f"   :effect {_conjunction(effects, '   ')})"
    )


def _requirements(domain: Domain) -> list[str]:
    reqs = {":strips"}
    if _typed(domain):
        reqs.add(":typing")
    acts = domain.actions.values()
    if any(a.precondition.negative for a in acts):
        reqs.add(":negative-preconditions")
    if any(a.precondition.equal or a.precondition.not_equal for a in acts):
        reqs.add(":equality")
    if domain.has_action_costs:
        reqs.add(":action-costs")
    return sorted(reqs)


def _typed(domain: Domain) -> bool:
    return any(t != ROOT_TYPE for t in domain.types)


def write_domain(domain: Domain) -> str:
    """PDDL text for ``domain``."""
    typed = _typed(domain)
    out = [f"(define (domain {domain.name})", f"  (:requirements {' '.join(_requirements(domain))})"]
    if typed:
        types = [f"{t} - {parent}" for t, parent in domain.types.items() if t != ROOT_TYPE and parent]
        out.append("  (:types " + " ".join(types) + ")")
    if domain.constants:
        out.append(f"  (:constants {_typed_names(dict(domain.constants), typed)})")
    preds = [f"({p.name}{' ' if p.parameters else ''}{_params(p.parameters, typed)})" for p in domain.predicates.values()]
    out.append("  (:predicates " + "\n    ".join(preds) + ")")
    functions = dict(domain.functions)
    if domain.has_action_costs and "total-cost" not in functions:
        out.append("  (:functions (total-cost) - number"
                   + "".join(f"\n    ({f.name} {_params(f.parameters, typed)}) - number" for f in functions.values()) + ")")
    elif functions:
        out.append("  (:functions " + "\n    ".join(
            f"({f.name}{' ' if f.parameters else ''}{_params(f.parameters, typed)}) - number" for f in functions.values()) + ")")
    out += [_action(a, typed) for a in domain.actions.values()]
    return "\n".join(out) + ")\n"


def _number(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def write_problem(problem: Problem, domain: Domain) -> str:
    """PDDL text for ``problem`` (a problem of ``domain``)."""
    typed = _typed(domain)
    init = [str(a) for a in sorted(problem.init)]
    init += [f"(= {fn} {_number(v)})" for fn, v in problem.function_values.items()]
    if domain.has_action_costs and not any(fn.predicate == "total-cost" for fn in problem.function_values):
        init.append("(= (total-cost) 0)")
    out = [
        f"(define (problem {problem.name}) (:domain {problem.domain_name})",
        f"  (:objects {_typed_names(dict(problem.objects), typed)})",
        "  (:init " + "\n    ".join(init) + ")",
        f"  (:goal {_conjunction(problem.goal.literals(), '  ')})",
    ]
    if problem.metric:
        out.append(f"  (:metric {problem.metric[0]} {problem.metric[1]})")
    return "\n".join(out) + ")\n"


__all__ = ["write_domain", "write_problem"]

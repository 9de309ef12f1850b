"""Read a PDDL problem from the located s-expression tree into an sct ``Problem``.

The goal is any condition ``syntax`` reads (ADL included); ``:init`` lists ground atoms and
``(= (f ...) number)`` values, and no derived predicate (those follow from the domain's rules).
In a domain with action costs, ``(total-cost)`` starts at 0 when ``:init`` gives it no value.
"""

from __future__ import annotations

from sct_sdk.budget import check
from sct_sdk.model import Atom, Domain, Problem

from . import syntax
from .domain_reader import header, typed_objects
from .sexpr import SList, Source, Sym
from .syntax import TOTAL_COST, Scope, expect_list, expect_sym, unsupported

_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")


def read_problem(form: SList, src: Source, domain: Domain) -> Problem:
    """The problem of a ``(define (problem ...) ...)`` form; its ``:domain`` name may differ."""
    name = header(src, form, "problem")
    sections: dict[str, list[SList]] = {key: [] for key in _SECTIONS}
    for node in form[2:]:
        node = expect_list(src, node, "a problem section such as (:init ...)")
        key = node[0] if node and isinstance(node[0], Sym) else None
        if key == ":constraints":
            raise unsupported(src, node, "constraints (:constraints)")
        if key not in sections:
            raise src.error(node, f"unknown problem section '{key}'" if key else "expected a problem section such as (:init ...)")
        if sections[key] and key != ":objects":
            raise src.error(node, f"section {key} given twice")
        sections[key].append(node)
    domain_name = domain.name
    if sections[":domain"]:
        d = sections[":domain"][0]
        if len(d) != 2:
            raise src.error(d, "expected (:domain <name>)")
        domain_name = str(expect_sym(src, d[1], "a domain name"))
    objects = typed_objects(src, sections[":objects"], domain.types, dict(domain.constants), "object")
    scope = Scope(src, domain.types, domain.predicates, domain.functions, {**domain.constants, **objects},
                  where="init", object_word="object", derived=domain.derived)
    init, values = _init(scope, sections[":init"])
    if domain.has_action_costs and Atom(TOTAL_COST) not in values:
        values[Atom(TOTAL_COST)] = 0.0  # as the IPC's planners read it, and as the writer states it
    if not sections[":goal"]:
        raise src.error(form, "the problem has no (:goal ...)")
    goal_node = sections[":goal"][0]
    if len(goal_node) != 2:
        raise src.error(goal_node, f"(:goal ...) takes one condition, got {len(goal_node) - 1}")
    scope.where = "goal"
    goal = syntax.condition(scope, goal_node[1])
    metric = _metric(src, sections[":metric"][0]) if sections[":metric"] else None
    return Problem(name, domain_name, objects, frozenset(init), goal, values, metric)


def _init(scope: Scope, sections: list[SList]) -> tuple[list[Atom], dict[Atom, float]]:
    src = scope.src
    atoms: list[Atom] = []
    values: dict[Atom, float] = {}
    for section in sections:
        for node in section[1:]:
            check()
            node = expect_list(src, node, "an atom or (= (function ...) number)")
            if node and node[0] == "=":
                if len(node) != 3:
                    raise src.error(node, f"'=' in :init takes a function term and a number, got {len(node) - 1} arguments")
                fn = syntax.atom(scope, expect_list(src, node[1], "a function term (f ...)"), scope.functions, "function")
                value = syntax.parse_number(expect_sym(src, node[2], "a number"))
                if value is None:
                    raise src.error(node[2], f"expected a number, found '{node[2]}'")
                if fn in values:
                    raise src.error(node, f"{fn} is given a value twice")
                values[fn] = value
            elif node and node[0] == "not":
                raise src.error(node, "negative literal in :init (the initial state lists only true atoms)")
            else:
                a = syntax.atom(scope, node)
                if a.predicate in scope.derived:
                    raise src.error(node, f"the derived predicate '{a.predicate}' in :init (derived predicates "
                                          "follow from the domain's :derived rules; the initial state does not list them)")
                atoms.append(a)
    return atoms, values


def _metric(src: Source, node: SList) -> tuple[str, str]:
    if len(node) != 3 or node[1] not in ("minimize", "maximize"):
        raise src.error(node, "expected (:metric minimize|maximize <expression>)")
    expr = node[2]
    if not (isinstance(expr, SList) and len(expr) == 1 and expr[0] == TOTAL_COST):
        raise unsupported(src, expr, "a metric other than (total-cost)")
    return str(node[1]), f"({TOTAL_COST})"


__all__ = ["read_problem"]

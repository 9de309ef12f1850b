"""Read a PDDL domain from the located s-expression tree into an sct ``Domain``.

Normalises what tarski would refuse although it is fine (sections out of order, a missing
``:precondition``, undeclared requirements, a type declared twice, ``object`` listed as a
type) and refuses, with ``file:line:col``, what is wrong or outside the supported fragment
(``syntax``: STRIPS, typing, negative literals, equality, action costs and ADL).

``(:derived (p ?x - t ...) <condition>)`` sections become ``Axiom`` s: ``p`` must be declared in
``:predicates`` with as many parameters; a head variable without a type takes the declared
one, a typed one must fit it; the body may use the head's variables (and quantify others).
No action effect may change a derived predicate.  The requirements are computed from the
constructs used (``requirements.needed``), whatever the domain declares (``:adl``, ...).
"""

from __future__ import annotations

from dataclasses import replace

from sct_sdk.model import ROOT_TYPE, ActionSchema, Atom, Axiom, Condition, Domain, Parameter, PredicateDef

from . import syntax
from .requirements import needed
from .sexpr import Node, SList, Source, Sym
from .syntax import Scope, expect_list, expect_name, expect_sym, unsupported

_SECTIONS = (":requirements", ":types", ":constants", ":predicates", ":functions", ":derived", ":action")
_REFUSED_SECTIONS = {
    ":durative-action": "durative actions (:durative-action)",
    ":constraints": "constraints (:constraints)",
    ":process": "processes (:process)",
    ":event": "events (:event)",
}


def read_domain(form: SList, src: Source) -> Domain:
    """The domain of a ``(define (domain ...) ...)`` form (see ``sexpr.read_define``)."""
    name = header(src, form, "domain")
    sections: dict[str, list[SList]] = {key: [] for key in _SECTIONS}
    for node in form[2:]:
        node = expect_list(src, node, "a domain section such as (:predicates ...)")
        key = node[0] if node and isinstance(node[0], Sym) else None
        if key in _REFUSED_SECTIONS:
            raise unsupported(src, node, _REFUSED_SECTIONS[key])
        if key not in sections:
            raise src.error(node, f"unknown domain section '{key}'" if key else "expected a domain section such as (:predicates ...)")
        sections[key].append(node)
    types = _types(src, sections[":types"])
    constants = typed_objects(src, sections[":constants"], types, {}, "constant")
    predicates = _declarations(src, sections[":predicates"], types, "predicate")
    functions = _declarations(src, sections[":functions"], types, "function")
    axioms = tuple(_axiom(Scope(src, types, predicates, functions, constants), node) for node in sections[":derived"])
    derived = frozenset(a.head.predicate for a in axioms)
    actions: dict[str, ActionSchema] = {}
    for node in sections[":action"]:
        scope = Scope(src, types, predicates, functions, constants, where="", derived=derived)
        action = _action(scope, node)
        if action.name in actions:
            raise src.error(node[1], f"duplicate definition of action '{action.name}'")
        actions[action.name] = action
    domain = Domain(name, (), types, constants, predicates, functions, actions, axioms)
    return replace(domain, requirements=needed(domain))


def header(src: Source, form: SList, kind: str) -> str:
    """The name in ``(define (<kind> <name>) ...)``."""
    if len(form) < 2 or not isinstance(form[1], SList) or len(form[1]) != 2 or form[1][0] != kind:
        raise src.error(form, f"expected (define ({kind} <name>) ...)")
    return str(expect_sym(src, form[1][1], f"a {kind} name"))


# --- declarations ---------------------------------------------------------------------------------
def _types(src: Source, sections: list[SList]) -> dict[str, str | None]:
    types: dict[str, str | None] = {ROOT_TYPE: None}
    where: dict[str, Node] = {}
    for section in sections:
        for name, parent, node in syntax.typed_list(src, section[1:], "type name", allow_either=False):
            assert isinstance(parent, str)
            if name == ROOT_TYPE:
                if parent != ROOT_TYPE:
                    raise src.error(name, f"the root type 'object' cannot have a parent ('{parent}')")
                continue
            if name.startswith(("?", ":")):
                raise src.error(name, f"'{name}' is not a type name")
            old = types.get(name)
            if old is not None and old != ROOT_TYPE and parent != ROOT_TYPE and old != parent:
                raise unsupported(src, name, f"type '{name}' with two parents ('{old}' and '{parent}')")
            if old is None or old == ROOT_TYPE:
                types[name] = parent
                where[name] = node
            types.setdefault(parent, ROOT_TYPE)
    for name in types:
        _check_acyclic(src, types, name, where)
    return types


def _check_acyclic(src: Source, types: dict[str, str | None], name: str, where: dict[str, Node]) -> None:
    seen = {name}
    current = types[name]
    while current is not None:
        if current in seen:
            raise src.error(where.get(name, 0), f"type '{name}' is its own ancestor")
        seen.add(current)
        current = types.get(current)


def typed_objects(src: Source, sections: list[SList], types, known: dict[str, str], word: str) -> dict[str, str]:
    """Typed object (or constant) names; an object that repeats a constant with its type is dropped."""
    out: dict[str, str] = {}
    for section in sections:
        for name, t, node in syntax.typed_list(src, section[1:], f"{word} name", allow_either=False):
            assert isinstance(t, str)
            if name.startswith(("?", ":")):
                raise src.error(name, f"'{name}' is not a valid {word} name")
            syntax.check_type_exists(src, types, t, node)
            if name in out:
                raise src.error(name, f"duplicate definition of {word} '{name}'")
            if name in known:
                if known[name] != t:
                    raise src.error(name, f"{word} '{name}' of type '{t}' repeats the domain constant '{name}' "
                                          f"of type '{known[name]}'")
                continue
            out[str(name)] = t
    return out


def _declarations(src: Source, sections: list[SList], types, kind: str) -> dict[str, PredicateDef]:
    """Predicate or function declarations ``(name ?a - t ...)`` (functions may end in ``- number``)."""
    out: dict[str, PredicateDef] = {}
    for section in sections:
        items = section[1:]
        i = 0
        while i < len(items):
            node = items[i]
            i += 1
            if kind == "function" and node == "-":
                if i >= len(items) or items[i] != "number":
                    raise unsupported(src, items[i] if i < len(items) else node, "object fluents (functions not of type number)")
                i += 1
                continue
            decl = expect_list(src, node, f"a {kind} declaration ({kind} ?x - type ...)")
            if not decl:
                raise src.error(decl, f"empty {kind} declaration")
            name = expect_name(src, decl[0], f"a {kind} name")
            if name in out:
                raise src.error(name, f"duplicate definition of {kind} '{name}'")
            out[str(name)] = PredicateDef(str(name), _parameters(src, decl[1:], types, f"{kind} '{name}'", unique=False))
    return out


def _parameters(src: Source, items: list[Node], types, where: str, unique: bool = True) -> tuple[Parameter, ...]:
    """Typed variables; declarations of predicates and functions may repeat a name."""
    return tuple(p for p, _, _ in syntax.typed_variables(src, items, types, where, unique))


# --- derived predicates -------------------------------------------------------------------------
def _axiom(scope: Scope, node: SList) -> Axiom:
    """``(:derived (p ?x - t ...) <condition>)``."""
    src = scope.src
    if len(node) != 3:
        raise src.error(node, f"(:derived ...) takes a head (p ?x - type ...) and a condition, got {len(node) - 1} part(s)")
    head = expect_list(src, node[1], "the derived predicate and its variables (p ?x - type ...)")
    if not head:
        raise src.error(head, "empty head in (:derived ...): expected (p ?x - type ...)")
    name = expect_name(src, head[0], "a predicate name")
    decl = scope.predicates.get(name)
    if decl is None:
        raise src.error(name, f"derived predicate '{name}' is not declared in :predicates")
    where = f"derived predicate '{name}'"
    found = syntax.typed_variables(src, head[1:], scope.types, where)
    if len(found) != decl.arity:
        raise src.error(head, f"wrong number of arguments for predicate '{name}' in {where}: "
                              f"expected {decl.arity}, got {len(found)}")
    params = []
    for (param, var, type_node), declared in zip(found, decl.parameters):
        if type_node is var:  # untyped: the declared type
            param = Parameter(param.name, declared.type)
        elif not syntax.is_compatible(scope.types, param.type, declared.type):
            raise src.error(type_node, f"'{var}' of type {syntax.type_text(param.type)} cannot be an argument of "
                                       f"predicate '{name}' (expects {syntax.type_text(declared.type)}) in {where}")
        params.append(param)
    scope.where = where
    scope.variables = {p.name: p.type for p in params}
    body = syntax.condition(scope, node[2])
    return Axiom(Atom(str(name), tuple(p.name for p in params)), tuple(params), body)


# --- actions ------------------------------------------------------------------------------------
def _action(scope: Scope, node: SList) -> ActionSchema:
    src = scope.src
    if len(node) < 2:
        raise src.error(node, "(:action) needs a name")
    name = expect_name(src, node[1], "an action name")
    where = f"action '{name}'"
    parts: dict[str, Node] = {}
    body = node[2:]
    if len(body) % 2:
        raise src.error(body[-1], f"'{body[-1]}' in {where} has no value" if isinstance(body[-1], Sym)
                        else f"unexpected list in {where} (expected :parameters, :precondition or :effect before it)")
    for key, value in zip(body[::2], body[1::2]):
        if key not in (":parameters", ":precondition", ":effect"):
            if isinstance(key, Sym) and key.startswith(":"):
                raise src.error(key, f"unknown keyword '{key}' in {where}")
            raise src.error(key, f"expected :parameters, :precondition or :effect in {where}, found '{key}'"
                            if isinstance(key, Sym) else f"expected :parameters, :precondition or :effect in {where}, found a list")
        if key in parts:
            raise src.error(key, f"{key} given twice in {where}")
        parts[key] = value
    params_node = parts.get(":parameters")
    params = _parameters(src, expect_list(src, params_node, "a parameter list"), scope.types, where) if params_node is not None else ()
    scope.where = where
    scope.variables = {p.name: p.type for p in params}
    pre = syntax.condition(scope, parts[":precondition"]) if ":precondition" in parts else Condition()
    eff = syntax.effect(scope, parts[":effect"]) if ":effect" in parts else syntax.Effect()
    return ActionSchema(str(name), params, pre, tuple(eff.add), tuple(eff.delete), eff.cost, tuple(eff.conditional))


__all__ = ["read_domain", "header", "typed_objects"]

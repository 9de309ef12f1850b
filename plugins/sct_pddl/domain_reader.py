"""Read a PDDL domain from the located s-expression tree into an sct ``Domain``.

Normalises what tarski would refuse although it is fine (sections out of order, a missing
``:precondition``, undeclared requirements, a type declared twice, ``object`` listed as a
type) and refuses, with ``file:line:col``, what is wrong or outside the supported fragment.
"""

from __future__ import annotations

from sct_sdk.model import ROOT_TYPE, ActionSchema, Condition, Domain, Parameter, PredicateDef

from . import syntax
from .sexpr import Node, SList, Source, Sym
from .syntax import Scope, expect_list, expect_name, expect_sym, unsupported

_SECTIONS = (":requirements", ":types", ":constants", ":predicates", ":functions", ":action")
_REFUSED_SECTIONS = {
    ":derived": "derived predicates (:derived)",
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
    used: set[str] = set()
    actions: dict[str, ActionSchema] = {}
    for node in sections[":action"]:
        scope = Scope(src, types, predicates, functions, constants, where="", used=used)
        action = _action(scope, node)
        if action.name in actions:
            raise src.error(node[1], f"duplicate definition of action '{action.name}'")
        actions[action.name] = action
    requirements = _requirements(types, predicates, actions, used, functions)
    return Domain(name, requirements, types, constants, predicates, functions, actions)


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
    params = []
    seen: set[str] = set()
    for name, t, node in syntax.typed_list(src, items, "variable"):
        if not name.startswith("?") or len(name) == 1:
            raise src.error(name, f"expected a variable (?name) in {where}, found '{name}'")
        if unique and name in seen:
            raise src.error(name, f"duplicate parameter '{name}' in {where}")
        seen.add(name)
        syntax.check_type_exists(src, types, t, node)
        params.append(Parameter(str(name), t))
    return tuple(params)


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
    return ActionSchema(str(name), params, pre, tuple(eff.add), tuple(eff.delete), eff.cost)


def _requirements(types, predicates, actions: dict[str, ActionSchema], used: set[str], functions) -> tuple[str, ...]:
    """The requirements the domain's constructs need (declared ones are not trusted)."""
    reqs = {":strips"} | used
    typed_params = any(p.type != ROOT_TYPE for d in predicates.values() for p in d.parameters)
    typed_params |= any(p.type != ROOT_TYPE for a in actions.values() for p in a.parameters)
    if len(types) > 1 or typed_params:
        reqs.add(":typing")
    if functions or any(a.cost is not None for a in actions.values()):
        reqs.add(":action-costs")
    return tuple(sorted(reqs))


__all__ = ["read_domain", "header", "typed_objects"]

"""Shared readers for the parts of PDDL that domains and problems both use.

Typed lists, terms, atoms, conditions (preconditions and goals) and effects, read from the
located s-expression tree with every check done here, so each error names its ``line:col``.
The supported fragment is STRIPS with typing, negative literals, equality and action costs;
anything else is refused with ``UnsupportedPDDLError``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from sct_sdk.errors import PDDLError, UnsupportedPDDLError
from sct_sdk.model import ROOT_TYPE, Atom, Condition, CostExpr, PredicateDef, TypeRef

from .sexpr import Node, SList, Source, Sym

TOTAL_COST = "total-cost"

#: Constructs outside the fragment, with the words used to refuse them.
_UNSUPPORTED = {
    "or": "disjunction 'or'",
    "imply": "implication 'imply'",
    "exists": "quantifier 'exists'",
    "forall": "quantifier 'forall'",
    "when": "conditional effect 'when'",
    "<": "numeric comparison '<'",
    ">": "numeric comparison '>'",
    "<=": "numeric comparison '<='",
    ">=": "numeric comparison '>='",
    "decrease": "numeric effect 'decrease'",
    "assign": "numeric effect 'assign'",
    "scale-up": "numeric effect 'scale-up'",
    "scale-down": "numeric effect 'scale-down'",
}
_SUPPORTED_NOTE = "(supported: STRIPS, typing, negative preconditions, equality, action costs)"


def unsupported(src: Source, node: Node, what: str) -> PDDLError:
    """An ``UnsupportedPDDLError`` naming the construct ``what`` at ``node``."""
    return src.error(node, f"{what} is not supported {_SUPPORTED_NOTE}", UnsupportedPDDLError)


@dataclass
class Scope:
    """What a condition or effect may refer to, and where errors go."""

    src: Source
    types: Mapping[str, str | None]
    predicates: Mapping[str, PredicateDef]
    functions: Mapping[str, PredicateDef]
    #: objects and constants that may appear, with their types.
    objects: Mapping[str, str]
    #: variables in scope (action parameters) with their types; empty for problems.
    variables: Mapping[str, TypeRef] = field(default_factory=dict)
    #: for messages: "action 'stack'", "goal", "init".
    where: str = ""
    #: what an unknown non-variable term is called: "constant" in domains, "object" in problems.
    object_word: str = "constant"
    used: set[str] = field(default_factory=set)  # requirement flags met: negation, equality


# --- names and typed lists ------------------------------------------------------------------
def expect_sym(src: Source, node: Node, what: str) -> Sym:
    if not isinstance(node, Sym):
        raise src.error(node, f"expected {what}, found a list")
    return node


def expect_name(src: Source, node: Node, what: str) -> Sym:
    """A symbol that starts with a letter, as PDDL's names do (an action or predicate named
    ``-`` is a slip no reader of PDDL takes)."""
    name = expect_sym(src, node, what)
    if not name[0].isalpha():
        raise src.error(name, f"expected {what}, found '{name}': a name starts with a letter")
    return name


def expect_list(src: Source, node: Node, what: str) -> SList:
    if not isinstance(node, SList):
        raise src.error(node, f"expected {what}, found '{node}'")
    return node


def type_ref(src: Source, node: Node, allow_either: bool = True) -> TypeRef:
    """A type name or ``(either t1 t2 ...)`` (as a tuple)."""
    if isinstance(node, Sym):
        if node == "-" or node.startswith(("?", ":")):
            raise src.error(node, f"expected a type name after '-', found '{node}'")
        return str(node)
    if not node or node[0] != "either":
        raise src.error(node, "expected a type name or (either ...) after '-'")
    if not allow_either:
        raise unsupported(src, node, "an (either ...) type for a type or an object")
    names = [str(expect_sym(src, t, "a type name")) for t in node[1:]]
    if not names:
        raise src.error(node, "(either) needs at least one type")
    return names[0] if len(names) == 1 else tuple(names)


def typed_list(src: Source, items: list[Node], what: str, allow_either: bool = True) -> list[tuple[Sym, TypeRef, Node]]:
    """``a b - t c - (either u v) d`` -> ``[(a, t, <t node>), ..., (d, object, d)]``."""
    out: list[tuple[Sym, TypeRef, Node]] = []
    pending: list[Sym] = []
    i, n = 0, len(items)
    while i < n:
        item = items[i]
        if item == "-" and isinstance(item, Sym):
            if not pending:
                raise src.error(item, f"'-' without a {what} before it")
            if i + 1 >= n:
                raise src.error(item, "'-' must be followed by a type")
            t = type_ref(src, items[i + 1], allow_either)
            out += [(name, t, items[i + 1]) for name in pending]
            pending = []
            i += 2
            continue
        if not isinstance(item, Sym):
            raise src.error(item, f"expected a {what}, found a list")
        pending.append(item)
        i += 1
    out += [(name, ROOT_TYPE, name) for name in pending]
    return out


def check_type_exists(src: Source, types: Mapping[str, str | None], t: TypeRef, node: Node) -> None:
    for name in (t,) if isinstance(t, str) else t:
        if name not in types:
            raise src.error(node, f"undefined type '{name}'")


def is_compatible(types: Mapping[str, str | None], actual: TypeRef, expected: TypeRef) -> bool:
    """True when a term of type ``actual`` may stand where ``expected`` is wanted."""
    wanted = (expected,) if isinstance(expected, str) else expected
    if ROOT_TYPE in wanted:
        return True
    for start in (actual,) if isinstance(actual, str) else actual:
        current: str | None = start
        seen = 0
        while current is not None and seen <= len(types):
            if current in wanted:
                return True
            current = types.get(current)
            seen += 1
    return False


def _type_text(t: TypeRef) -> str:
    return t if isinstance(t, str) else "(either " + " ".join(t) + ")"


# --- terms and atoms ----------------------------------------------------------------------------
def term(scope: Scope, node: Node) -> tuple[str, TypeRef]:
    """A variable or an object/constant name with its type."""
    src = scope.src
    if not isinstance(node, Sym):
        if node and isinstance(node[0], Sym) and node[0] in scope.functions:
            raise unsupported(src, node, f"numeric term ({node[0]} ...) here (numeric fluents)")
        raise src.error(node, "expected a variable or an object name, found a list")
    if node.startswith("?"):
        t = scope.variables.get(node)
        if t is None:
            raise src.error(node, f"undeclared variable '{node}' in {scope.where}")
        return node, t
    t = scope.objects.get(node)
    if t is None:
        raise src.error(node, f"undefined {scope.object_word} '{node}' in {scope.where}")
    return node, t


def atom(scope: Scope, node: SList, table: Mapping[str, PredicateDef] | None = None, kind: str = "predicate") -> Atom:
    """``(p t1 ... tn)`` checked against the predicate (or function) table."""
    src = scope.src
    if not node:
        raise src.error(node, f"empty list where a {kind} application was expected")
    head = node[0]
    if not isinstance(head, Sym):
        raise src.error(head, f"expected a {kind} name, found a list")
    table = scope.predicates if table is None else table
    decl = table.get(head)
    if decl is None:
        if head in _UNSUPPORTED:
            raise unsupported(src, head, _UNSUPPORTED[head])
        if kind == "predicate" and head in scope.functions:
            raise unsupported(src, head, f"numeric fluent '{head}' used as a condition")
        raise src.error(head, f"undefined {kind} '{head}' in {scope.where}")
    args = node[1:]
    if len(args) != len(decl.parameters):
        raise src.error(node, f"wrong number of arguments for {kind} '{head}' in {scope.where}: "
                              f"expected {len(decl.parameters)}, got {len(args)}")
    names = []
    for arg, param in zip(args, decl.parameters):
        name, t = term(scope, arg)
        if not is_compatible(scope.types, t, param.type):
            raise src.error(arg, f"'{name}' of type {_type_text(t)} cannot be an argument of {kind} '{head}' "
                                 f"(expects {_type_text(param.type)}) in {scope.where}")
        names.append(name)
    return Atom(str(head), tuple(names))


# --- conditions -------------------------------------------------------------------------------
def condition(scope: Scope, node: Node) -> Condition:
    """A conjunction of literals: atoms, ``(not atom)``, ``(= a b)``, ``(not (= a b))``."""
    pos: list[Atom] = []
    neg: list[Atom] = []
    eq: list[tuple[str, str]] = []
    neq: list[tuple[str, str]] = []
    src = scope.src

    def literal(n: Node, negated: bool) -> None:
        n = expect_list(src, n, "a condition")
        if not n:
            if negated:
                raise src.error(n, "(not ()) is not a condition")
            return
        head = n[0]
        if head == "and":
            if negated:
                raise unsupported(src, head, "negated conjunction (not (and ...))")
            for sub in n[1:]:
                literal(sub, False)
        elif head == "not":
            if len(n) != 2:
                raise src.error(n, f"'not' takes exactly one condition, got {len(n) - 1}")
            if negated:
                raise unsupported(src, head, "double negation (not (not ...))")
            literal(n[1], True)
        elif head == "=":
            if len(n) != 3:
                raise src.error(n, f"'=' takes exactly two terms, got {len(n) - 1}")
            if any(isinstance(x, SList) for x in n[1:]):
                raise unsupported(src, n, "numeric comparison '='")
            pair = (term(scope, n[1])[0], term(scope, n[2])[0])
            scope.used.add(":equality")
            (neq if negated else eq).append(pair)
        else:
            a = atom(scope, n)
            if negated:
                scope.used.add(":negative-preconditions")
            (neg if negated else pos).append(a)

    literal(node, False)
    return Condition(tuple(pos), tuple(neg), tuple(eq), tuple(neq))


# --- effects ------------------------------------------------------------------------------------
@dataclass
class Effect:
    add: list[Atom] = field(default_factory=list)
    delete: list[Atom] = field(default_factory=list)
    cost: CostExpr | None = None


def effect(scope: Scope, node: Node) -> Effect:
    """Add and delete atoms and an ``(increase (total-cost) <number or (f ...)>)`` cost."""
    out = Effect()
    src = scope.src

    def walk(n: Node) -> None:
        n = expect_list(src, n, "an effect")
        if not n:
            return
        head = n[0]
        if head == "and":
            for sub in n[1:]:
                walk(sub)
        elif head == "not":
            if len(n) != 2:
                raise src.error(n, f"'not' takes exactly one atom, got {len(n) - 1}")
            inner = expect_list(src, n[1], "an atom")
            if inner and inner[0] in ("and", "not", "when", "forall", "increase"):
                raise unsupported(src, inner[0], f"'{inner[0]}' inside a negative effect")
            out.delete.append(atom(scope, inner))
        elif head == "increase":
            cost = _increase(scope, n)
            if out.cost is not None:
                raise unsupported(src, n, "a second (increase (total-cost) ...) in one action")
            out.cost = cost
        else:
            out.add.append(atom(scope, n))

    walk(node)
    return out


def _increase(scope: Scope, n: SList) -> CostExpr:
    src = scope.src
    if len(n) != 3:
        raise src.error(n, f"'increase' takes a fluent and a value, got {len(n) - 1} arguments")
    target, value = n[1], n[2]
    if not (isinstance(target, SList) and len(target) == 1 and target[0] == TOTAL_COST):
        name = target[0] if isinstance(target, SList) and target else target
        raise unsupported(src, target, f"numeric fluent '{name}' (only (total-cost) may be increased)")
    if TOTAL_COST not in scope.functions:
        raise src.error(target, "(total-cost) is used but not declared in :functions")
    if isinstance(value, Sym):
        number = parse_number(value)
        if number is None:
            raise src.error(value, f"expected a number or a function term as the cost, found '{value}'")
        if number < 0:
            raise src.error(value, f"negative action cost {value}")
        return number
    if value and value[0] == TOTAL_COST:
        raise unsupported(src, value, "a cost that depends on (total-cost)")
    if value and isinstance(value[0], Sym) and value[0] in ("+", "-", "*", "/"):
        raise unsupported(src, value, f"arithmetic '{value[0]}' in a cost")
    return atom(scope, value, scope.functions, "function")


def parse_number(tok: str) -> float | None:
    try:
        value = float(tok)
    except ValueError:
        return None
    return value if value == value and abs(value) != float("inf") else None

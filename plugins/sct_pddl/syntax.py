"""Shared readers for the parts of PDDL that domains and problems both use.

Typed lists, terms, atoms, conditions (preconditions, goals, effect conditions and
derived-predicate bodies) and effects, read from the located s-expression tree with every
check done here, so each error names its ``line:col``.

The supported fragment: STRIPS with typing, negative literals, equality and action costs, and
ADL: conditions built with ``and``, ``or``, ``not`` (of anything), ``imply``, ``exists`` and
``forall`` (typed variables, ``either`` types), effects built with ``and``, ``forall`` and
``when``, and derived predicates (``domain_reader``).  A condition is read into a ``Condition``:
the top-level conjunction flattened, its literals in ``positive`` / ``negative`` / ``equal`` /
``not_equal`` and every other conjunct kept as written, as a ``Formula``, in ``formulas``;
the only rewrites are ``(not (not f))`` -> ``f`` and nested or one-part ``and`` s flattened.
A quantified variable must have a new name: one that is already in scope (an action parameter,
a variable of an enclosing quantifier, a derived predicate's head variable) is refused, as
tarski refuses it.  Effects: unconditional literals at the top level go to ``add`` / ``delete``;
the literals of each ``forall`` or ``when`` become one ``ConditionalEffect`` (nested ``forall`` s
join their variables, nested ``when`` s their conditions; ``(when c (forall ...))`` and
``(when c1 (when c2 ...))``, which PDDL's grammar does not allow but Fast Downward reads, are
read the same way).  ``(increase (total-cost) ...)`` is taken at the top level of an effect only.
Anything else (numeric fluents, ...) is refused with ``UnsupportedPDDLError``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

from sct_sdk.errors import PDDLError, UnsupportedPDDLError
from sct_sdk.model import (
    ROOT_TYPE,
    And,
    Atom,
    Condition,
    ConditionalEffect,
    CostExpr,
    Equals,
    Exists,
    Forall,
    Formula,
    Imply,
    Not,
    Or,
    Parameter,
    PredicateDef,
    TypeRef,
)

from .sexpr import Node, SList, Source, Sym

TOTAL_COST = "total-cost"

#: Constructs outside the fragment, with the words used to refuse them.
_UNSUPPORTED = {
    "<": "numeric comparison '<'",
    ">": "numeric comparison '>'",
    "<=": "numeric comparison '<='",
    ">=": "numeric comparison '>='",
    "decrease": "numeric effect 'decrease'",
    "assign": "numeric effect 'assign'",
    "scale-up": "numeric effect 'scale-up'",
    "scale-down": "numeric effect 'scale-down'",
}
_SUPPORTED_NOTE = ("(supported: STRIPS, typing, negative preconditions, equality, action costs, and ADL: "
                   "and/or/not/imply/exists/forall conditions, forall/when effects, derived predicates)")

#: the words that build conditions and effects, which no atom may start with
_CONDITION_WORDS = ("and", "or", "not", "imply", "exists", "forall")
_EFFECT_WORDS = ("and", "not", "forall", "when", "increase")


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
    #: variables in scope (action parameters, quantified variables) with their types; empty for problems.
    variables: Mapping[str, TypeRef] = field(default_factory=dict)
    #: for messages: "action 'stack'", "goal", "init", "derived predicate 'p'".
    where: str = ""
    #: what an unknown non-variable term is called: "constant" in domains, "object" in problems.
    object_word: str = "constant"
    #: the derived predicates: no effect may change them, no :init may list them.
    derived: frozenset[str] = frozenset()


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
    """``a b - t c - (either u v) d`` -> ``[(a, t, <t node>), ..., (d, object, d)]``
    (an untyped name comes with itself as its type node)."""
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


def typed_variables(src: Source, items: list[Node], types, where: str, unique: bool = True
                    ) -> list[tuple[Parameter, Sym, Node]]:
    """Typed variables (``?x - t``) with the node of each name and of its type; declarations
    of predicates and functions may repeat a name (``unique=False``)."""
    out = []
    seen: set[str] = set()
    for name, t, node in typed_list(src, items, "variable"):
        if not name.startswith("?") or len(name) == 1:
            raise src.error(name, f"expected a variable (?name) in {where}, found '{name}'")
        if unique and name in seen:
            raise src.error(name, f"duplicate parameter '{name}' in {where}")
        seen.add(name)
        check_type_exists(src, types, t, node)
        out.append((Parameter(str(name), t), name, node))
    return out


def is_compatible(types: Mapping[str, str | None], actual: TypeRef, expected: TypeRef) -> bool:
    """True when a term of type ``actual`` may stand where ``expected`` is wanted: each type of
    an ``(either ...)`` ``actual`` is (a subtype of) one of ``expected`` (as tarski, which
    widens an ``either`` to the nearest common supertype, wants it too)."""
    wanted = (expected,) if isinstance(expected, str) else expected
    if ROOT_TYPE in wanted:
        return True
    return all(_fits(types, start, wanted) for start in ((actual,) if isinstance(actual, str) else actual))


def _fits(types: Mapping[str, str | None], start: str, wanted: tuple[str, ...]) -> bool:
    current: str | None = start
    seen = 0
    while current is not None and seen <= len(types):
        if current in wanted:
            return True
        current = types.get(current)
        seen += 1
    return False


def type_text(t: TypeRef) -> str:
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
        if head in _CONDITION_WORDS or head in _EFFECT_WORDS:
            raise src.error(head, f"'{head}' cannot stand here in {scope.where}: expected a {kind} application")
        raise src.error(head, f"undefined {kind} '{head}' in {scope.where}")
    args = node[1:]
    if len(args) != len(decl.parameters):
        raise src.error(node, f"wrong number of arguments for {kind} '{head}' in {scope.where}: "
                              f"expected {len(decl.parameters)}, got {len(args)}")
    names = []
    for arg, param in zip(args, decl.parameters):
        name, t = term(scope, arg)
        if not is_compatible(scope.types, t, param.type):
            raise src.error(arg, f"'{name}' of type {type_text(t)} cannot be an argument of {kind} '{head}' "
                                 f"(expects {type_text(param.type)}) in {scope.where}")
        names.append(name)
    return Atom(str(head), tuple(names))


# --- conditions -------------------------------------------------------------------------------
def quantified_variables(scope: Scope, node: Node, word: str) -> tuple[Parameter, ...]:
    """The typed variable list of a ``forall`` or ``exists`` (condition or effect): at least one
    variable, each new to the scope, each type declared (``either`` allowed)."""
    src = scope.src
    items = expect_list(src, node, f"a variable list (?v - type ...) after '{word}'")
    found = typed_variables(src, items, scope.types, f"the variables of '{word}' in {scope.where}")
    if not found:
        raise src.error(items, f"'{word}' needs at least one variable, in {scope.where}")
    for param, name, _ in found:
        if param.name in scope.variables:
            raise src.error(name, f"variable '{name}' of '{word}' is already in scope in {scope.where} "
                                  "(a quantified variable needs a new name)")
    return tuple(p for p, _, _ in found)


def _within(scope: Scope, params: tuple[Parameter, ...]) -> Scope:
    return replace(scope, variables={**scope.variables, **{p.name: p.type for p in params}})


def _arity(src: Source, n: SList, word: str, wanted: int, what: str) -> None:
    if len(n) - 1 != wanted:
        raise src.error(n, f"'{word}' takes {what}, got {len(n) - 1} argument(s)")


def formula(scope: Scope, node: Node) -> Formula:
    """Any condition as one formula: ``and`` s flattened (one part stands alone), ``(not (not f))``
    read as ``f``, everything else as written; ``()`` is the empty conjunction."""
    src = scope.src
    n = expect_list(src, node, "a condition")
    if not n:
        return And(())
    head = n[0]
    if head == "and":
        parts: list[Formula] = []
        for sub in n[1:]:
            f = formula(scope, sub)
            parts += f.parts if isinstance(f, And) else [f]
        return parts[0] if len(parts) == 1 else And(tuple(parts))
    if head == "not":
        if len(n) != 2:
            raise src.error(n, f"'not' takes exactly one condition, got {len(n) - 1}")
        if isinstance(n[1], SList) and not n[1]:
            raise src.error(n[1], "(not ()) is not a condition")
        inner = formula(scope, n[1])
        return inner.part if isinstance(inner, Not) else Not(inner)
    if head == "or":
        return Or(tuple(formula(scope, sub) for sub in n[1:]))
    if head == "imply":
        _arity(src, n, "imply", 2, "exactly two conditions")
        return Imply(formula(scope, n[1]), formula(scope, n[2]))
    if head in ("exists", "forall"):
        _arity(src, n, head, 2, "a variable list and a condition")
        params = quantified_variables(scope, n[1], head)
        body = formula(_within(scope, params), n[2])
        return Exists(params, body) if head == "exists" else Forall(params, body)
    if head == "=":
        if len(n) != 3:
            raise src.error(n, f"'=' takes exactly two terms, got {len(n) - 1}")
        if any(isinstance(x, SList) for x in n[1:]):
            raise unsupported(src, n, "numeric comparison '='")
        return Equals(term(scope, n[1])[0], term(scope, n[2])[0])
    if head == "when":
        raise src.error(head, f"'when' is an effect, not a condition, in {scope.where}")
    return atom(scope, n)


def split(f: Formula) -> Condition:
    """The conjuncts of ``f`` sorted into a ``Condition``: literals into their fields, the rest
    into ``formulas``."""
    pos: list[Atom] = []
    neg: list[Atom] = []
    eq: list[tuple[str, str]] = []
    neq: list[tuple[str, str]] = []
    rest: list[Formula] = []
    for part in f.parts if isinstance(f, And) else (f,):
        if isinstance(part, Atom):
            pos.append(part)
        elif isinstance(part, Equals):
            eq.append((part.left, part.right))
        elif isinstance(part, Not) and isinstance(part.part, Atom):
            neg.append(part.part)
        elif isinstance(part, Not) and isinstance(part.part, Equals):
            neq.append((part.part.left, part.part.right))
        else:
            rest.append(part)
    return Condition(tuple(pos), tuple(neg), tuple(eq), tuple(neq), tuple(rest))


def condition(scope: Scope, node: Node) -> Condition:
    """A precondition, goal, effect condition or derived-predicate body (see ``formula``)."""
    return split(formula(scope, node))


def conjoin(a: Condition, b: Condition) -> Condition:
    """Both conditions: ``a``'s conjuncts, then ``b``'s, field by field."""
    return Condition(a.positive + b.positive, a.negative + b.negative, a.equal + b.equal,
                     a.not_equal + b.not_equal, a.formulas + b.formulas)


# --- effects ------------------------------------------------------------------------------------
@dataclass
class Effect:
    add: list[Atom] = field(default_factory=list)
    delete: list[Atom] = field(default_factory=list)
    cost: CostExpr | None = None
    conditional: list[ConditionalEffect] = field(default_factory=list)


@dataclass
class _Part:
    """The literals of one ``forall`` / ``when`` (or of the top level: no word)."""

    word: str | None
    parameters: tuple[Parameter, ...] = ()
    condition: Condition = field(default_factory=Condition)
    add: list[Atom] = field(default_factory=list)
    delete: list[Atom] = field(default_factory=list)


def effect(scope: Scope, node: Node) -> Effect:
    """Add and delete atoms, ``forall`` / ``when`` effects (see the module's doc) and an
    ``(increase (total-cost) <number or (f ...)>)`` cost."""
    out = Effect()
    src = scope.src
    top = _Part(None)
    parts = [top]

    def literal(sc: Scope, n: SList) -> Atom:
        a = atom(sc, n)
        if a.predicate in sc.derived:
            raise src.error(n, f"an effect of {sc.where} changes the derived predicate '{a.predicate}' "
                               "(derived predicates follow from their :derived rules; no action may change them)")
        return a

    def walk(n: Node, sc: Scope, part: _Part) -> None:
        n = expect_list(src, n, "an effect")
        if not n:
            return
        head = n[0]
        if head == "and":
            for sub in n[1:]:
                walk(sub, sc, part)
        elif head == "not":
            if len(n) != 2:
                raise src.error(n, f"'not' takes exactly one atom, got {len(n) - 1}")
            inner = expect_list(src, n[1], "an atom")
            if inner and inner[0] in ("and", "not", "when", "forall", "increase"):
                raise unsupported(src, inner[0], f"'{inner[0]}' inside a negative effect")
            part.delete.append(literal(sc, inner))
        elif head == "increase":
            if part.word is not None:
                raise unsupported(src, n, f"(increase ...) inside '{part.word}' (a conditional or "
                                          "quantified action cost)")
            cost = _increase(sc, n)
            if out.cost is not None:
                raise unsupported(src, n, "a second (increase (total-cost) ...) in one action")
            out.cost = cost
        elif head == "forall":
            _arity(src, n, "forall", 2, "a variable list and an effect")
            params = quantified_variables(sc, n[1], "forall")
            inner_part = _Part("forall", part.parameters + params, part.condition)
            parts.append(inner_part)
            walk(n[2], _within(sc, params), inner_part)
        elif head == "when":
            _arity(src, n, "when", 2, "a condition and an effect")
            inner_part = _Part("when", part.parameters, conjoin(part.condition, condition(sc, n[1])))
            parts.append(inner_part)
            walk(n[2], sc, inner_part)
        elif head in ("or", "imply", "exists", "="):
            raise src.error(head, f"'{head}' is a condition, not an effect, in {sc.where} "
                                  "(an effect is a literal, (and ...), (forall ...) or (when ...))")
        else:
            part.add.append(literal(sc, n))

    walk(node, scope, top)
    for part in parts:
        if not (part.add or part.delete):
            continue
        if part.parameters or part.condition:
            out.conditional.append(ConditionalEffect(part.parameters, part.condition, tuple(part.add), tuple(part.delete)))
        else:
            out.add += part.add
            out.delete += part.delete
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

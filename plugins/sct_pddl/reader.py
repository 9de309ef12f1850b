"""Parse PDDL with tarski and convert tarski's objects to the sct data model."""

from __future__ import annotations

import logging
import re

from sct_sdk.errors import PDDLError, UnsupportedPDDLError
from sct_sdk.model import ROOT_TYPE, ActionSchema, Atom, Condition, Domain, Parameter, PredicateDef, Problem

from .writer import write_domain

_BUILTIN_SORTS = {"Real", "Integer", "Natural", "number"}
_THEORY_FUNCTIONS = {"total-cost", "ite"}  # tarski's non-strict mode loads the "ite" theory
_LOCATION = re.compile(r"line (\d+):(\d+)\s*(.*)", re.S)


def _reader(strict: bool):
    from tarski.io import PDDLReader

    logging.getLogger().setLevel(logging.ERROR)  # tarski warns on harmless name mismatches
    return PDDLReader(raise_on_error=True, strict_with_requirements=strict)


def _term(t) -> str:
    from tarski.syntax import Variable

    return t.symbol if isinstance(t, Variable) else t.name


def _atom(a) -> Atom:
    return Atom(a.predicate.name, tuple(_term(t) for t in a.subterms))


def _condition(formula, filename: str, where: str) -> Condition:
    """Flatten a conjunction of literals into a ``Condition``."""
    from tarski.syntax import Atom as TAtom, CompoundFormula, Connective, Tautology
    from tarski.syntax.builtins import BuiltinPredicateSymbol as B

    pos, neg, eq, neq = [], [], [], []

    def literal(f, negated: bool) -> None:
        if isinstance(f, TAtom):
            symbol = f.predicate.symbol
            if symbol in (B.EQ, B.NE):
                pair = (_term(f.subterms[0]), _term(f.subterms[1]))
                (neq if (symbol == B.NE) != negated else eq).append(pair)
            else:
                (neg if negated else pos).append(_atom(f))
            return
        if isinstance(f, CompoundFormula) and f.connective == Connective.Not:
            literal(f.subformulas[0], not negated)
            return
        raise UnsupportedPDDLError(f"{where}: unsupported construct {f} (only conjunctions of literals)", filename)

    def walk(f) -> None:
        if isinstance(f, Tautology):
            return
        if isinstance(f, CompoundFormula) and f.connective == Connective.And:
            for sub in f.subformulas:
                walk(sub)
            return
        literal(f, False)

    walk(formula)
    return Condition(tuple(pos), tuple(neg), tuple(eq), tuple(neq))


def _located(exc: Exception, filename: str) -> PDDLError:
    text = str(exc)
    m = _LOCATION.search(text)
    if m:
        return PDDLError(m.group(3).strip() or text, filename, int(m.group(1)), int(m.group(2)) + 1)
    return PDDLError(text, filename)


def _sort_name(sort) -> str:
    return sort.name


def parse_domain(text: str, filename: str = "<string>") -> Domain:
    """Parse a (normalised) PDDL domain text."""
    from tarski.fstrips import AddEffect, DelEffect
    from tarski.syntax import Tautology

    reader = _reader(strict=False)
    try:
        reader.parse_domain_string(text)
    except Exception as exc:
        raise _located(exc, filename) from None
    lang = reader.problem.language
    types = {ROOT_TYPE: None}
    for sort, parent in lang.immediate_parent.items():
        if sort.name not in _BUILTIN_SORTS and sort.name != ROOT_TYPE:
            types[sort.name] = parent.name if parent is not None else ROOT_TYPE
    constants = {c.name: c.sort.name for c in lang.constants()}
    predicates = {}
    for p in lang.predicates:
        if isinstance(p.symbol, str):
            predicates[p.name] = PredicateDef(p.name, tuple(Parameter(f"?x{i}", s.name) for i, s in enumerate(p.sort)))
    functions = {}
    for f in lang.functions:
        if isinstance(f.symbol, str) and f.name not in _THEORY_FUNCTIONS:
            functions[f.name] = PredicateDef(f.name, tuple(Parameter(f"?x{i}", s.name) for i, s in enumerate(f.domain)))
    actions = {}
    for a in reader.problem.actions.values():
        where = f"action '{a.name}'"
        add, delete = [], []
        for e in a.effects:
            if not isinstance(e.condition, Tautology):
                raise UnsupportedPDDLError(f"{where}: conditional effects are not supported", filename)
            if isinstance(e, AddEffect):
                add.append(_atom(e.atom))
            elif isinstance(e, DelEffect):
                delete.append(_atom(e.atom))
            else:
                raise UnsupportedPDDLError(f"{where}: unsupported effect {e}", filename)
        actions[a.name] = ActionSchema(
            a.name,
            tuple(Parameter(v.symbol, v.sort.name) for v in a.parameters),
            _condition(a.precondition, filename, where),
            tuple(add),
            tuple(delete),
        )
    return Domain(reader.problem.domain_name, (), types, constants, predicates, functions, actions)


def parse_problem(text: str, domain: Domain, filename: str = "<string>") -> Problem:
    """Parse a (normalised) PDDL problem text of ``domain``."""
    from tarski.syntax import Atom as TAtom

    reader = _reader(strict=True)  # the written domain declares exactly what it needs
    reader.parse_domain_string(write_domain(domain))
    try:
        problem = reader.parse_instance_string(text)
    except Exception as exc:
        raise _located(exc, filename) from None
    init, values = [], {}
    for item in problem.init.as_atoms():
        if isinstance(item, TAtom):
            init.append(_atom(item))
        else:
            term, value = item
            values[Atom(term.symbol.name, tuple(_term(t) for t in term.subterms))] = float(value.symbol)
    objects = {c.name: c.sort.name for c in problem.language.constants() if c.name not in domain.constants}
    goal = _condition(problem.goal, filename, "goal")
    return Problem(problem.name, problem.domain_name, objects, frozenset(init), goal, values)

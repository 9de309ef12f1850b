"""How a name written in a plan or state (possibly a bare integer) resolves to an object of a task.

The paper's list format writes objects as integers: ``[unstack, 3, 7, 0]``.  With a task at
hand, a term resolves like this (names are compared lower-case):

1. a term that is exactly the name of an object or constant is that object;
2. an integer ``N`` (written without sign) stands for the objects whose name is a prefix
   without digits followed by ``N`` with no leading zeros, e.g. ``3`` for ``b3`` or
   ``block3`` (not ``b03``, not ``b13``).  Only objects whose type fits the parameter of the
   action or predicate at that position count, when that parameter is known;
3. exactly one candidate: that object.  Several: ``PlanFormatError`` "ambiguous", naming the
   candidates.  None: the integer is kept as written, like any other term that is not an
   object, and a validator reports the unknown object (the same verdict as for a wrong name).
Without a task, terms are kept as written (lower-cased).
"""

from __future__ import annotations

import re

from sct_sdk.errors import PlanFormatError
from sct_sdk.model import Task, TypeRef

_NUMBERED = re.compile(r"^([^\d]*?)(0|[1-9]\d*)$")


class ObjectResolver:
    """Resolves the terms of one task; builds its number index once and resolves each distinct
    (term, type) once (a plan repeats its objects)."""

    def __init__(self, task: Task | None):
        self.task = task
        self.objects = task.objects if task is not None else {}
        self._by_number: dict[str, list[str]] = {}
        for name in self.objects:
            m = _NUMBERED.match(name)
            if m and m.group(1) and not m.group(1)[-1:].isdigit():
                self._by_number.setdefault(m.group(2), []).append(name)
        self._resolved: dict[tuple[str, TypeRef | None], str] = {}
        self._types: dict[tuple[str, bool], tuple[TypeRef, ...] | None] = {}

    def parameter_types(self, symbol: str, actions: bool) -> tuple[TypeRef, ...] | None:
        """The parameter types of an action (``actions``) or predicate, if the task has it."""
        if self.task is None:
            return None
        key = (symbol, actions)
        if key not in self._types:
            table = self.task.domain.actions if actions else self.task.domain.predicates
            decl = table.get(symbol)
            self._types[key] = tuple(p.type for p in decl.parameters) if decl is not None else None
        return self._types[key]

    def resolve_args(self, terms: list[str], types: tuple[TypeRef, ...] | None) -> tuple[str, ...]:
        """The objects ``terms`` name (see the module docstring), the i-th narrowed by ``types[i]``
        when ``types`` fits them (a wrong arity is for the validator to report)."""
        if types is None or len(types) != len(terms):
            types = (None,) * len(terms)
        resolved, out = self._resolved, []
        for term, expected in zip(terms, types):
            found = resolved.get((term, expected))
            if found is None:
                found = resolved[term, expected] = self._resolve(term.lower(), expected)
            out.append(found)
        return tuple(out)

    def _resolve(self, term: str, expected: TypeRef | None) -> str:
        if self.task is None or term in self.objects or not term.isdigit():
            return term
        candidates = self._by_number.get(term.lstrip("0") or "0", []) if term == (term.lstrip("0") or "0") else []
        if expected is not None and len(candidates) > 1:
            domain = self.task.domain
            candidates = [c for c in candidates if domain.is_subtype(self.objects[c], expected)]
        if len(candidates) == 1:
            return candidates[0]
        if not candidates:
            return term
        raise PlanFormatError(f"ambiguous object '{term}': it could be any of {', '.join(sorted(candidates))}")

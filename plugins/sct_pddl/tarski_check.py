"""Check that tarski (strict about requirements) reads what sct parsed, as sct writes it.

Every parsed domain and problem goes through here, so whatever sct accepts is also a task
that tarski-based tools (grounding, Fast Downward's translator) read.  tarski's language
objects cannot be copied, so a problem check needs a fresh parse of the domain (~5 ms for a
small one): the parse made by the domain check is kept for the first problem of that domain.
tarski has no ``either`` types and wants distinct names for types, objects and predicates:
the check widens the one and renames the others (see ``_spelling``).
"""

from __future__ import annotations

import logging
import weakref

from sct_sdk.errors import PDDLError
from sct_sdk.model import ROOT_TYPE, Domain, Problem, TypeRef

from .writer import Spelling, write_domain, write_problem


#: (id of a Domain, renamed types) -> a tarski reader that has parsed it and nothing else.
_unused_readers: dict[tuple[int, tuple[str, ...]], object] = {}


def _reader():
    from tarski.io import PDDLReader

    logging.getLogger("tarski").setLevel(logging.ERROR)  # it warns on a domain-name mismatch
    return PDDLReader(raise_on_error=True, strict_with_requirements=True)


#: Words tarski's grammar does not take as the name of an object or a type.
_RESERVED = {"object", "either", "number"}


def _fresh(name: str, taken: set[str]) -> str:
    new = f"x-{name}"
    while new in taken:
        new = "x" + new
    taken.add(new)
    return new


def _spelling(domain: Domain, objects) -> tuple[Spelling, tuple]:
    """How tarski is to see the task: a type, object or constant that shares its name with a
    predicate, a function or a type, is a word tarski reserves or starts with no letter
    (``3``, which the paper's list format suggests) is renamed, and
    ``(either a b)`` becomes the nearest common supertype of ``a`` and ``b``."""
    symbols = {*domain.predicates, *domain.functions}
    taken = symbols | set(domain.types) | set(objects)
    types = {t: _fresh(t, taken) for t in domain.types if t in symbols or t in objects or t in _RESERVED and t != ROOT_TYPE}
    renamed = {o: _fresh(o, taken) for o in objects if o in symbols or o in _RESERVED or not o[0].isalpha()}

    def type_text(t: TypeRef) -> str:
        if not isinstance(t, str):
            chains = [domain.ancestors(x) for x in t]
            t = next((a for a in chains[0] if all(a in c for c in chains[1:])), ROOT_TYPE)
        return types.get(t, t)

    return Spelling(type_text, renamed), (tuple(types.items()), tuple(renamed.items()))


def _parse_domain(domain: Domain, objects, filename: str, line: int, col: int, keep: bool):
    spelling, renamed = _spelling(domain, objects)
    key = (id(domain), renamed)
    reader = _unused_readers.pop(key, None)
    if reader is None:
        reader = _reader()
        try:
            reader.parse_domain_string(write_domain(domain, spelling))
        except Exception as exc:  # tarski raises many unrelated types
            raise PDDLError(f"tarski does not read this domain: {exc}", filename, line, col) from None
    if keep:
        _unused_readers[key] = reader
        weakref.finalize(domain, _unused_readers.pop, key, None)
    return reader, spelling


def check_domain(domain: Domain, filename: str = "<string>", line: int = 1, col: int = 1) -> None:
    """Raise ``PDDLError`` at ``line:col`` when tarski refuses ``domain`` as sct writes it."""
    _parse_domain(domain, domain.constants, filename, line, col, keep=True)


def check_problem(problem: Problem, domain: Domain, filename: str = "<string>", line: int = 1, col: int = 1) -> None:
    """Raise ``PDDLError`` at ``line:col`` when tarski refuses ``problem`` as sct writes it."""
    reader, spelling = _parse_domain(domain, {**domain.constants, **problem.objects}, filename, line, col, keep=False)
    try:
        reader.parse_instance_string(write_problem(problem, domain, spelling))
    except Exception as exc:
        raise PDDLError(f"tarski does not read this problem: {exc}", filename, line, col) from None

"""Check that tarski (strict about requirements) reads what sct parsed, as sct writes it.

Every parsed domain goes through here, so whatever sct accepts is also a task that
tarski-based tools (grounding, Fast Downward's translator) read.  tarski's language objects
cannot be copied, so a problem check needs a fresh parse of the domain (~5 ms for a small
one): the parse made by the domain check is kept for the first problem of that domain.
tarski has no ``either`` types and wants distinct names for types, objects and predicates:
the check widens the one and renames the others (see ``_spelling``).

What is checked where (``SCT_TARSKI_CHECK``; ``check_with_tarski=False`` turns every check off):

- ``domain`` (the default): a domain once per text tarski reads (its SHA-256, with the tarski
  version), then remembered in this process and on disk (``$SCT_CACHE_DIR/tarski``, default
  ``~/.cache/sct/tarski``; ``SCT_CACHE_DIR=`` empty keeps it in memory only): importing tarski
  and its ANTLR parser (~0.3 s) is paid once per domain, not once per process or per problem.
  A problem is checked by tarski when it comes with a fresh domain check (the first problem of
  that domain in the process that checked it); every other problem is checked by sct's own
  reader (declared objects, types, arities, requirements), which reads no problem tarski would
  refuse (``tests/test_tarski_cache.py`` fuzzes that).  Only acceptances are remembered: a
  refused domain is parsed again, and refused again, each time.
- ``all``: every domain and every problem, each time, no cache (the behaviour before issue 13).
- ``off``: no tarski check (sct's reader alone).

What tarski reads of ADL (tarski 0.9.1, probed construct by construct) and how the check
meets it (``_for_tarski``):

- read and cross-checked as sct writes them: ``and``, ``or``, ``not`` of anything, ``imply``,
  ``exists``, ``forall`` (typed variables; ``either`` widened as above), ``=``, constants, in
  preconditions, goals and ``when`` conditions; effects with ``forall`` (nested too), ``when``
  over literals, ``forall`` over ``when``.  tarski checks every name, arity, argument sort and
  variable binding there, as for STRIPS.
- ``(:derived ...)``: tarski refuses every derived-predicate rule, so the text tarski reads has
  no ``:derived`` section (the derived predicates stay declared) and, instead, one action per
  rule, ``sct-derived-<n>``, with the head's variables as parameters, the body as precondition
  and the head as its only effect: tarski still checks each body (names, arities, sorts,
  bindings) and each head against the predicate's declaration.  Not cross-checked, sct's reader
  alone: the ``:derived`` syntax itself, that no action changes a derived predicate and that
  no ``:init`` lists one.
- ``(or)`` and ``(or f)``, which tarski refuses (it wants two disjuncts), are written for it as
  ``(not (and))`` and ``f``.
- sct refuses itself what tarski refuses and the model has no form for: a quantified variable
  named like a variable in scope, a quantifier without variables; ``(when c (forall ...))`` and
  ``(when c1 (when c2 ...))`` (not PDDL, tarski refuses them) reach tarski as ``forall``/``when``.
"""

from __future__ import annotations

import hashlib
import logging
import os
import re
import sys
import weakref
from dataclasses import replace
from pathlib import Path

from sct_sdk.errors import PDDLError
from sct_sdk.model import (
    ROOT_TYPE,
    ActionSchema,
    And,
    Condition,
    Domain,
    Exists,
    Forall,
    Formula,
    Imply,
    Not,
    Or,
    Problem,
    TypeRef,
)

from .writer import Spelling, write_domain, write_problem


#: (id of a Domain, renamed types) -> a tarski reader that has parsed it and nothing else.
_unused_readers: dict[tuple[int, tuple[str, ...]], object] = {}

#: keys (``_key``) of the domain texts tarski accepted, in this process
_accepted: set[str] = set()

#: bumped when what is checked, or how the text tarski reads is written, changes
CHECK_VERSION = "2"

MODES = ("domain", "all", "off")


def mode() -> str:
    """``SCT_TARSKI_CHECK``: ``domain`` (default), ``all`` or ``off``."""
    value = os.environ.get("SCT_TARSKI_CHECK", "").strip().lower() or "domain"
    if value not in MODES:
        raise PDDLError(f"SCT_TARSKI_CHECK={value!r}: expected one of {', '.join(MODES)}", "<environment>", 1, 1)
    return value


def cache_dir() -> Path | None:
    """Where accepted domains are remembered across processes (``None``: in memory only)."""
    root = os.environ.get("SCT_CACHE_DIR")
    if root is None:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        root = os.path.join(base, "sct")
    return Path(root) / "tarski" if root.strip() else None


_version: list[str] = []


def _tarski_version() -> str:
    """tarski's installed version, from its ``dist-info`` folder name (no import)."""
    if not _version:
        found = "unknown"
        for folder in sys.path:
            try:
                names = os.listdir(folder or ".")
            except OSError:
                continue
            match = next((n for n in names if n.startswith("tarski-") and n.endswith(".dist-info")), None)
            if match:
                found = match[len("tarski-"):-len(".dist-info")]
                break
        _version.append(found)
    return _version[0]


def _key(text: str) -> str:
    digest = hashlib.sha256(f"{CHECK_VERSION}\0{_tarski_version()}\0{text}".encode()).hexdigest()
    return digest


def _known(key: str) -> bool:
    if key in _accepted:
        return True
    folder = cache_dir()
    if folder is not None and (folder / key).is_file():
        _accepted.add(key)
        return True
    return False


def _remember(key: str) -> None:
    _accepted.add(key)
    folder = cache_dir()
    if folder is None:
        return
    try:  # a cache that cannot be written only costs the next process a check
        folder.mkdir(parents=True, exist_ok=True)
        tmp = folder / f".{key}.{os.getpid()}"
        tmp.write_text(f"accepted by tarski {_tarski_version()}\n")
        os.replace(tmp, folder / key)
    except OSError:
        pass


def clear_memory() -> None:
    """Forget this process's accepted domains and kept readers (tests, benchmarks)."""
    _accepted.clear()
    _unused_readers.clear()


def _reader():
    from tarski.io import PDDLReader

    logging.getLogger("tarski").setLevel(logging.ERROR)  # it warns on a domain-name mismatch
    return PDDLReader(raise_on_error=True, strict_with_requirements=True)


#: Words tarski's grammar does not take as the name of an object or a type.
#: words tarski's grammar takes as keywords, which it reads as no type or object name (probed one by one)
_RESERVED = {
    "object", "either", "number", "define", "domain", "problem", "and", "or", "not", "imply", "exists", "forall",
    "when", "increase", "decrease", "assign", "scale-up", "scale-down", "minimize", "maximize", "always",
    "sometime", "within", "preference", "is-violated", "sometime-after", "sometime-before", "always-within",
    "hold-during", "hold-after", "at-most-once", "int", "float",
}


_ODD_CHARACTER = re.compile(r"[^A-Za-z0-9_-]")


def _fresh(name: str, taken: set[str]) -> str:
    """A name tarski reads for ``name``: ``x-`` before it, each character no PDDL name has
    (``=``, ``#``, ...) spelt as ``u`` and its code."""
    new = "x-" + _ODD_CHARACTER.sub(lambda m: f"u{ord(m.group()):x}", name)
    while new in taken:
        new = "x" + new
    taken.add(new)
    return new


def _spelling(domain: Domain, objects) -> tuple[Spelling, tuple]:
    """How tarski is to see the task: a type, object or constant that shares its name with a
    predicate, a function or a type, is a word tarski reserves, starts with no letter (``3``,
    which the paper's list format suggests) or holds a character no PDDL name has is renamed, and
    ``(either a b)`` becomes the nearest common supertype of ``a`` and ``b``."""
    symbols = {*domain.predicates, *domain.functions}
    taken = symbols | set(domain.types) | set(objects)
    types = {t: _fresh(t, taken) for t in domain.types if t in symbols or t in objects or t != ROOT_TYPE and (
        t in _RESERVED or not t[0].isalpha() or _ODD_CHARACTER.search(t))}
    renamed = {o: _fresh(o, taken) for o in objects
               if o in symbols or o in _RESERVED or not o[0].isalpha() or _ODD_CHARACTER.search(o)}

    def type_text(t: TypeRef) -> str:
        if not isinstance(t, str):
            chains = [domain.ancestors(x) for x in t]
            t = next((a for a in chains[0] if all(a in c for c in chains[1:])), ROOT_TYPE)
        return types.get(t, t)

    return Spelling(type_text, renamed), (tuple(types.items()), tuple(renamed.items()))


# --- the task as tarski is to read it --------------------------------------------------------------
def _respell(f: Formula) -> Formula:
    """``f`` with every ``(or)`` as ``(not (and))`` and every ``(or g)`` as ``g``."""
    if isinstance(f, Or):
        parts = tuple(_respell(p) for p in f.parts)
        return Not(And(())) if not parts else parts[0] if len(parts) == 1 else Or(parts)
    if isinstance(f, And):
        return And(tuple(_respell(p) for p in f.parts))
    if isinstance(f, Not):
        return Not(_respell(f.part))
    if isinstance(f, Imply):
        return Imply(_respell(f.condition), _respell(f.then))
    if isinstance(f, (Exists, Forall)):
        return type(f)(f.parameters, _respell(f.body))
    return f


def _condition(c: Condition) -> Condition:
    return replace(c, formulas=tuple(_respell(f) for f in c.formulas)) if c.formulas else c


def _for_tarski(domain: Domain) -> Domain:
    """``domain`` as tarski is to read it (see the module's doc): each derived-predicate rule as
    an action, ``(or)`` and ``(or f)`` respelt.  A STRIPS domain is itself."""
    if not domain.adl_features:
        return domain
    actions = {name: replace(a, precondition=_condition(a.precondition),
                             conditional=tuple(replace(ce, condition=_condition(ce.condition)) for ce in a.conditional))
               for name, a in domain.actions.items()}
    for i, axiom in enumerate(domain.axioms, 1):
        name = f"sct-derived-{i}"
        while name in actions:
            name = "x" + name
        actions[name] = ActionSchema(name, axiom.parameters, _condition(axiom.body), (axiom.head,))
    return replace(domain, actions=actions, axioms=())


def _problem_for_tarski(problem: Problem) -> Problem:
    return replace(problem, goal=_condition(problem.goal)) if problem.goal.formulas else problem


def _parse_domain(domain: Domain, objects, filename: str, line: int, col: int, keep: bool, use_cache: bool = False):
    """A tarski reader that has parsed ``domain`` (spelt for ``objects``) and the spelling;
    ``(None, spelling)`` when ``use_cache`` and that text is known to be accepted."""
    spelling, renamed = _spelling(domain, objects)
    key = (id(domain), renamed)
    reader = _unused_readers.pop(key, None)
    if reader is None:
        text = write_domain(_for_tarski(domain), spelling)
        digest = _key(text) if use_cache else None
        if digest is not None and _known(digest):
            return None, spelling
        reader = _reader()
        try:
            reader.parse_domain_string(text)
        except Exception as exc:  # tarski raises many unrelated types
            raise PDDLError(f"tarski does not read this domain: {exc}", filename, line, col) from None
        if digest is not None:
            _remember(digest)
    if keep:
        _unused_readers[key] = reader
        weakref.finalize(domain, _unused_readers.pop, key, None)
    return reader, spelling


def check_domain(domain: Domain, filename: str = "<string>", line: int = 1, col: int = 1) -> None:
    """Raise ``PDDLError`` at ``line:col`` when tarski refuses ``domain`` as sct writes it
    (in mode ``domain``, once per domain text: see the module's doc)."""
    how = mode()
    if how == "off":
        return
    _parse_domain(domain, domain.constants, filename, line, col, keep=True, use_cache=how == "domain")


def check_problem(problem: Problem, domain: Domain, filename: str = "<string>", line: int = 1, col: int = 1) -> None:
    """Raise ``PDDLError`` at ``line:col`` when tarski refuses ``problem`` as sct writes it
    (in mode ``domain``, only the problem that comes with a fresh domain check)."""
    how = mode()
    if how == "off":
        return
    objects = {**domain.constants, **problem.objects}
    if how == "domain":
        spelling, renamed = _spelling(domain, objects)
        if (id(domain), renamed) not in _unused_readers:
            return  # the domain's verdict was remembered, or its fresh parse was used: sct's reader decides
    reader, spelling = _parse_domain(domain, objects, filename, line, col, keep=False)
    try:
        reader.parse_instance_string(write_problem(_problem_for_tarski(problem), domain, spelling))
    except Exception as exc:
        raise PDDLError(f"tarski does not read this problem: {exc}", filename, line, col) from None

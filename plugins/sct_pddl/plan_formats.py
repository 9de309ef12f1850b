"""Plans and states as users and language models write them.

- IPC plan files: one ``(action arg ...)`` per line, ``;`` comments, blank lines; a leading
  step number ``3:`` and a trailing ``[duration]`` (as some planners print) are allowed.
- The paper's list format: plans ``[[unstack, 3, 7, 0], [stack, 3, 4, 0]]`` and states
  ``[[on-table, 5, 1], [top, 4]]``; items bare or quoted; integers resolve to objects as
  ``object_names`` documents.
- Any text holding ``<FINAL>...</FINAL>``: the last match counts (the paper's rule), and inside
  it either of the two formats above.

Everything is case-insensitive.  Unreadable text raises ``PlanFormatError`` saying what is
wrong and on which line.
"""

from __future__ import annotations

import re

from sct_sdk.errors import PlanFormatError
from sct_sdk.listformat import extract_final
from sct_sdk.model import Atom, Plan, State, Step, Task

from .object_names import ObjectResolver

_LIST_TOKEN = re.compile(r"""\s+|\[|\]|,|"[^"\n]*"|'[^'\n]*'|[^\s,\[\]"']+|["']""")
_WORDS = re.compile(r"[^\s,]+")  # commas between arguments, as models sometimes write, are ignored
_IPC_LINE = re.compile(r"^\s*(?:\d+(?:\.\d+)?\s*:\s*)?\(([^()]*)\)\s*(?:\[[^\]]*\])?\s*$")


def read_plan(text: str, task: Task | None = None) -> Plan:
    """A plan from IPC syntax, the list format, or a text holding ``<FINAL>`` (auto-detected)."""
    if "<FINAL>" in text:
        inner = extract_final(text)
        if inner is None:
            raise PlanFormatError(f"line {_line_of(text, text.rindex('<FINAL>'))}: <FINAL> is never closed by </FINAL>")
        return read_plan(inner, task)
    if _strip_comments(text).lstrip().startswith("["):
        return read_plan_list(text, task)
    return read_plan_ipc(text, task)


def read_plan_ipc(text: str, task: Task | None = None) -> Plan:
    """An IPC plan: one ``(action arg ...)`` per line."""
    resolver = ObjectResolver(task)
    steps = []
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";", 1)[0]
        if not line.strip():
            continue
        m = _IPC_LINE.match(line)
        if m is None:
            raise PlanFormatError(f"line {number}: expected one '(action arg ...)', found {line.strip()!r}")
        words = _WORDS.findall(m.group(1))
        if not words:
            raise PlanFormatError(f"line {number}: empty action '()'")
        steps.append(_step(words, resolver, f"line {number}"))
    return Plan(tuple(steps))


def read_plan_list(text: str, task: Task | None = None) -> Plan:
    """A plan in the list format ``[[action, arg, ...], ...]``."""
    resolver = ObjectResolver(task)
    return Plan(tuple(_step(words, resolver, f"line {line}") for words, line in _read_lists(text, "action")))


def read_state_list(text: str, task: Task | None = None) -> State:
    """A state in the list format ``[[predicate, arg, ...], ...]`` (a ``<FINAL>`` is looked into)."""
    inner = extract_final(text)
    resolver = ObjectResolver(task)
    atoms = []
    for words, line in _read_lists(text if inner is None else inner, "predicate"):
        name = words[0].lower()
        types = resolver.parameter_types(name, actions=False)
        args = _resolve_args(words[1:], types, resolver, f"line {line}: atom '{name}'")
        atoms.append(Atom(name, args))
    return frozenset(atoms)


def format_plan_ipc(plan: Plan) -> str:
    """IPC plan text, one step per line."""
    return "".join(f"{step}\n" for step in plan)


# --- helpers -------------------------------------------------------------------------------------
def _step(words: list[str], resolver: ObjectResolver, where: str) -> Step:
    name = words[0].lower()
    types = resolver.parameter_types(name, actions=True)
    return Step(name, _resolve_args(words[1:], types, resolver, f"{where}: action '{name}'"))


def _resolve_args(args: list[str], types, resolver: ObjectResolver, where: str) -> tuple[str, ...]:
    if types is not None and len(types) != len(args):
        types = None  # a wrong arity is for the validator to report; resolve without types
    return tuple(resolver.resolve(a, types[i] if types else None, where) for i, a in enumerate(args))


def _strip_comments(text: str) -> str:
    return "\n".join(line.split(";", 1)[0] for line in text.splitlines())


def _line_of(text: str, pos: int) -> int:
    """1-based line number of offset ``pos``."""
    return text.count("\n", 0, pos) + 1


def _read_lists(text: str, what: str) -> list[tuple[list[str], int]]:
    """``[[a, b], [c]]`` -> ``[(['a', 'b'], line), (['c'], line)]``; every inner list non-empty."""
    tokens = []
    for m in _LIST_TOKEN.finditer(text):
        tok = m.group()
        if tok[0].isspace():
            continue
        line = _line_of(text, m.start())
        if tok in ("'", '"'):
            raise PlanFormatError(f"line {line}: unclosed quote {tok}")
        tokens.append((tok, line))
    if not tokens or tokens[0][0] != "[":
        line = tokens[0][1] if tokens else 1
        raise PlanFormatError(f"line {line}: expected a list '[[{what}, ...], ...]'")
    items: list[tuple[list[str], int]] = []
    i = 1
    n = len(tokens)

    def at(k: int) -> tuple[str, int]:
        if k >= n:
            raise PlanFormatError(f"line {tokens[-1][1]}: the list is not closed (missing ']')")
        return tokens[k]

    while True:
        tok, line = at(i)
        if tok == "]":
            i += 1
            break
        if tok != "[":
            raise PlanFormatError(f"line {line}: expected '[' to start an {what} list, found {tok!r}")
        words: list[str] = []
        i += 1
        while True:
            tok, wline = at(i)
            i += 1
            if tok == "]":
                break
            if tok in ("[", ","):
                raise PlanFormatError(f"line {wline}: unexpected {tok!r} inside an {what} list")
            word = tok[1:-1].strip() if tok[0] in "'\"" else tok
            if not word:
                raise PlanFormatError(f"line {wline}: empty item {tok} in an {what} list")
            words.append(word)
            tok, wline = at(i)
            if tok == ",":
                i += 1
        if not words:
            raise PlanFormatError(f"line {line}: empty {what} list '[]'")
        items.append((words, line))
        tok, line = at(i)
        if tok == ",":
            i += 1
    if i < n:
        raise PlanFormatError(f"line {tokens[i][1]}: unexpected {tokens[i][0]!r} after the end of the list")
    return items

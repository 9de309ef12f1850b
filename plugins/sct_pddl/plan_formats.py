"""Plans and states as users and language models write them.

- IPC plan files: one ``(action arg ...)`` per line, ``;`` comments, blank lines; a leading
  step number ``3:`` and a trailing ``[duration]`` (as some planners print) are allowed.
- The paper's list format: plans ``[[unstack, 3, 7, 0], [stack, 3, 4, 0]]`` and states
  ``[[on-table, 5, 1], [top, 4]]``; items bare or quoted; integers resolve to objects as
  ``object_names`` documents.
- Any text holding ``<FINAL>...</FINAL>``: the last match counts (the paper's rule), and inside
  it either of the two formats above.

Everything is case-insensitive; a UTF-8 byte-order mark at the start is ignored.  Unreadable
text raises ``PlanFormatError`` saying what is wrong and on which line, quoting at most
``CLIP_LIMIT`` characters of it.  Every reader takes time linear in the text: the list
format is read by regular expressions without backtracking (possessive quantifiers), a run
of inner lists at a time, and only from an inner list with a mistake on token by token,
which reports the exact error; a line number is counted when an error needs one.
"""

from __future__ import annotations

import io
import re
from typing import Callable, TypeVar

from sct_sdk.errors import PlanFormatError, clip
from sct_sdk.listformat import extract_final
from sct_sdk.model import Atom, Plan, State, Step, Task

from .object_names import ObjectResolver

T = TypeVar("T")
#: one list-format token (whitespace, matched by none, is skipped)
_LIST_TOKEN = re.compile(r"""\[|\]|,|"[^"\n]*"|'[^'\n]*'|[^\s,\[\]"']+|["']""")
#: a run of inner lists without quotes, each with the comma after it (possessive: no backtracking)
_PLAIN_RUN = re.compile(r"""(?:\s*+\[[^\[\]"']*+\]\s*+,?)*+""")
_PLAIN_ITEM = re.compile(r"""\[([^\[\]"']*+)\]""")
#: what makes a plain inner list a mistake: empty, or a comma first or doubled
_PLAIN_MISTAKE = re.compile(r"\[\s*+[,\]]|,\s*+,")
#: one inner list ``[a, 'b', c]`` and the comma after it
_ITEM = re.compile(r"""\s*+\[((?:[^\[\]"']++|"[^"\n]*+"|'[^'\n]*+')*+)\]\s*+,?""")
_ITEM_TOKEN = re.compile(r""""[^"\n]*"|'[^'\n]*'|[^\s,"']+|,""")
_LIST_END = re.compile(r"\s*+\]\s*+\Z")
_SPACE = re.compile(r"\s*+")
_COMMENTS = re.compile(r"(?:\s*+;[^\n]*+)*+\s*+")  # blank lines and ';' comment lines
_IPC_LINE = re.compile(r"\s*+(?:\d+(?:\.\d+)?\s*:\s*)?\(([^()]*+)\)\s*+(?:\[[^\]]*+\]\s*+)?\Z")
_BOM = "\ufeff"


def read_plan(text: str, task: Task | None = None) -> Plan:
    """A plan from IPC syntax, the list format, or a text holding ``<FINAL>`` (auto-detected)."""
    text = _without_bom(text)
    if "<FINAL>" in text:
        inner = extract_final(text)
        if inner is None:
            raise PlanFormatError(f"line {_line_of(text, text.rindex('<FINAL>'))}: <FINAL> is never closed by </FINAL>")
        return read_plan(inner, task)
    if text.startswith("[", _COMMENTS.match(text).end()):
        return read_plan_list(text, task)
    return read_plan_ipc(text, task)


def read_plan_ipc(text: str, task: Task | None = None) -> Plan:
    """An IPC plan: one ``(action arg ...)`` per line (ended by ``\n``, ``\r\n`` or ``\r``)."""
    items: list[list[str]] = []
    numbers: list[int] = []
    for number, raw in enumerate(io.StringIO(_without_bom(text), newline=None), 1):
        line = raw.split(";", 1)[0] if ";" in raw else raw
        if line.isspace() or not line:
            continue
        m = _IPC_LINE.match(line)
        if m is None:
            raise PlanFormatError(f"line {number}: expected one '(action arg ...)', found {clip(line.strip())!r}")
        words = m.group(1).replace(",", " ").split()  # commas between arguments, as models write, are ignored
        if not words:
            raise PlanFormatError(f"line {number}: empty action '()'")
        items.append(words)
        numbers.append(number)
    resolver = ObjectResolver(task)
    return Plan(tuple(_each(items, lambda words: _step(words, resolver), numbers.__getitem__, "action")))


def read_plan_list(text: str, task: Task | None = None) -> Plan:
    """A plan in the list format ``[[action, arg, ...], ...]``."""
    text = _without_bom(text)
    resolver = ObjectResolver(task)
    items = _read_lists(text, "action")
    return Plan(tuple(_each(items, lambda words: _step(words, resolver), lambda k: _item_line(text, k), "action")))


def read_state_list(text: str, task: Task | None = None) -> State:
    """A state in the list format ``[[predicate, arg, ...], ...]`` (a ``<FINAL>`` is looked into)."""
    text = _without_bom(text)
    inner = extract_final(text)
    source = text if inner is None else inner
    resolver = ObjectResolver(task)
    items = _read_lists(source, "predicate")
    return frozenset(_each(items, lambda words: _atom(words, resolver), lambda k: _item_line(source, k), "atom"))


def format_plan_ipc(plan: Plan) -> str:
    """IPC plan text, one step per line."""
    return "".join(f"{step}\n" for step in plan)


# --- helpers -------------------------------------------------------------------------------------
def _without_bom(text: str) -> str:
    return text[1:] if text.startswith(_BOM) else text


def _each(items: list[list[str]], read: Callable[[list[str]], T], line: Callable[[int], int], what: str) -> list[T]:
    """``read(words)`` of every item (once per distinct item: a plan repeats its steps); an error
    it raises is given the line of the item (``line(index)``) and its name."""
    out: list[T] = []
    seen: dict[tuple[str, ...], T] = {}
    for index, words in enumerate(items):
        key = tuple(words)
        found = seen.get(key)
        if found is None:
            try:
                found = seen[key] = read(words)
            except PlanFormatError as exc:
                raise PlanFormatError(f"line {line(index)}: {what} {clip(words[0].lower())!r}: {exc}") from None
        out.append(found)
    return out


def _step(words: list[str], resolver: ObjectResolver) -> Step:
    name = words[0].lower()
    return Step(name, resolver.resolve_args(words[1:], resolver.parameter_types(name, actions=True)))


def _atom(words: list[str], resolver: ObjectResolver) -> Atom:
    name = words[0].lower()
    return Atom(name, resolver.resolve_args(words[1:], resolver.parameter_types(name, actions=False)))


def _line_of(text: str, pos: int) -> int:
    """1-based line number of offset ``pos``."""
    return text.count("\n", 0, pos) + 1


def _item_line(text: str, index: int) -> int:
    """The line of the ``index``-th inner list of a list-format text that reads: its ``[`` is
    the list token ``[`` after the outer one and ``index`` others."""
    brackets = (m for m in _LIST_TOKEN.finditer(text) if m.group() == "[")
    return _line_of(text, next(m for k, m in enumerate(brackets) if k == index + 1).start())


def _read_lists(text: str, what: str) -> list[list[str]]:
    """``[[a, b], [c]]`` -> ``[['a', 'b'], ['c']]``; every inner list non-empty.

    Runs of plain inner lists (no quotes) are taken by three regular expressions and a split
    each; an inner list with quotes by ``_ITEM``; from the first one with a mistake on,
    ``_scan`` reads token by token and raises the error it meets."""
    first = _SPACE.match(text).end()
    if not text.startswith("[", first):
        line = _line_of(text, first) if first < len(text) else 1
        raise PlanFormatError(f"line {line}: expected a list '[[{what}, ...], ...]'")
    items: list[list[str]] = []
    pos = first + 1
    while True:
        end = _PLAIN_RUN.match(text, pos).end()
        mistake = _PLAIN_MISTAKE.search(text, pos, end)
        if mistake is not None:  # the run ends before the inner list that holds it
            end = text.rfind("[", pos, mistake.start() + 1)
        items += [content.replace(",", " ").split() for content in _PLAIN_ITEM.findall(text, pos, end)]
        pos = end
        m = _ITEM.match(text, pos)
        if m is None or (words := _quoted_words(m.group(1))) is None:
            break
        items.append(words)
        pos = m.end()
    if _LIST_END.match(text, pos) is None:
        items += _scan(text, pos, what)
    return items


def _quoted_words(content: str) -> list[str] | None:
    """The words of an inner list's content, or ``None`` when it holds a mistake (an empty
    list or item, a comma first or doubled) for ``_scan`` to report."""
    words: list[str] = []
    after_word = False
    for tok in _ITEM_TOKEN.findall(content):
        if tok == ",":
            if not after_word:
                return None
            after_word = False
            continue
        word = tok[1:-1].strip() if tok[0] in "'\"" else tok
        if not word:
            return None
        words.append(word)
        after_word = True
    return words or None


def _scan(text: str, pos: int, what: str) -> list[list[str]]:
    """The inner lists from offset ``pos`` (inside the outer list, where no comma may come next)
    to the outer list's end, token by token; the first mistake raises, naming its line."""
    items: list[list[str]] = []
    words: list[str] | None = None  # the inner list being read; None between inner lists
    comma = True  # a comma now would be a mistake (just after '[', after a comma, at the start)
    start = pos  # where the inner list being read begins
    done = False  # the outer list is closed
    for m in _LIST_TOKEN.finditer(text, pos):
        tok, at = m.group(), m.start()
        if tok in ("'", '"'):
            raise PlanFormatError(f"line {_line_of(text, at)}: unclosed quote {tok}")
        if done:
            raise PlanFormatError(f"line {_line_of(text, at)}: unexpected {clip(tok)!r} after the end of the list")
        if words is None:
            if tok == "[":
                words, start, comma = [], at, True
            elif tok == "]":
                done = True
            elif tok == "," and not comma:
                comma = True
            else:
                raise PlanFormatError(f"line {_line_of(text, at)}: expected '[' to start an {what} list, "
                                      f"found {clip(tok)!r}")
        elif tok == "]":
            if not words:
                raise PlanFormatError(f"line {_line_of(text, start)}: empty {what} list '[]'")
            items.append(words)
            words, comma = None, False
        elif tok == "[" or (tok == "," and comma):
            raise PlanFormatError(f"line {_line_of(text, at)}: unexpected {tok!r} inside an {what} list")
        elif tok == ",":
            comma = True
        else:
            word = tok[1:-1].strip() if tok[0] in "'\"" else tok
            if not word:
                raise PlanFormatError(f"line {_line_of(text, at)}: empty item {clip(tok)} in an {what} list")
            words.append(word)
            comma = False
    if not done:  # the last token is the text's last non-space character
        raise PlanFormatError(f"line {_line_of(text, len(text.rstrip()) - 1)}: the list is not closed (missing ']')")
    return items

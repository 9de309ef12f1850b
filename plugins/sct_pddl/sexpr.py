"""A located s-expression reader for PDDL text as people and language models write it.

It finds the ``(define ...)`` form inside any surrounding text (markdown code fences, prose),
skips ``;`` comments, lower-cases every symbol (PDDL is case-insensitive) and keeps the source
offset of every token, so that any later check can report ``file:line:col``.
"""

from __future__ import annotations

import bisect
import re

from sct_sdk.budget import check
from sct_sdk.errors import PDDLError

_TOKEN = re.compile(r"[()]|;[^\n]*|\??[^\s();?]+|\?")
_DEFINE = re.compile(r"\(\s*define\b", re.IGNORECASE)
_HEADER = re.compile(r"\(\s*define\s*\(\s*(domain|problem)\b", re.IGNORECASE)
_BLANKS = re.compile(r"[ \t]*")
_BINARY = re.compile(r"[\x00-\x08\x0b\x0e-\x1f\x7f\ufffd\ud800-\udfff]")


class Sym(str):
    """A symbol (lower-cased) with the offset where it starts in the source text."""

    pos: int


class SList(list):
    """A parenthesised list of ``Sym`` and ``SList`` with the offset of its ``(``."""

    pos: int


Node = Sym | SList


class Source:
    """A text with its file name: turns offsets into ``line:col`` and builds located errors."""

    def __init__(self, text: str, filename: str):
        self.text = text
        self.filename = filename
        self._line_starts: list[int] | None = None

    def location(self, pos: int) -> tuple[int, int]:
        """1-based line and column of offset ``pos``."""
        if self._line_starts is None:
            self._line_starts = [0] + [m.end() for m in re.finditer("\n", self.text)]
        line = bisect.bisect_right(self._line_starts, pos)
        return line, pos - self._line_starts[line - 1] + 1

    def error(self, where: Node | int, message: str, cls: type[PDDLError] = PDDLError) -> PDDLError:
        """A ``PDDLError`` (or subclass ``cls``) located at a node or an offset."""
        pos = where if isinstance(where, int) else where.pos
        line, col = self.location(pos)
        return cls(message, self.filename, line, col)


def decode(data: str | bytes, filename: str) -> str:
    """The text of ``data``; bytes must be UTF-8.  Binary junk is refused with its place."""
    if isinstance(data, bytes):
        try:
            data = data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            text = data[: exc.start].decode("utf-8", errors="replace")
            raise Source(text, filename).error(len(text), "not UTF-8 text (binary data?)") from None
    m = _BINARY.search(data)
    if m:
        char = m.group()
        what = f"control character {char!r}" if char < "\x80" else "a character that is not UTF-8 text"
        raise Source(data, filename).error(m.start(), f"binary data: {what}")
    return data


def read_define(text: str, filename: str, kind: str) -> tuple[SList, Source]:
    """The ``(define (<kind> ...) ...)`` form of ``text`` (``kind``: ``domain`` or ``problem``).

    Text before the form and after it (prose, code fences, the other kind of form) is ignored;
    when several ``define`` forms are present, the first one of the wanted kind is read.
    """
    text = decode(text, filename)
    src = Source(text, filename)
    if not text.strip() or _only_comments(text):
        raise src.error(0, "empty file: no (define ...) form")
    start = None
    for m in _HEADER.finditer(text):
        if m.group(1).lower() == kind:
            start = m.start()
            break
    if start is None:
        m = _DEFINE.search(text)
        if m is None:
            first = re.search(r"\S", text)
            raise src.error(first.start() if first else 0, f"no (define ({kind} ...) ...) form found")
        start = m.start()
    form, end = _read_form(src, start)
    _check_trailing(src, start, end)
    return form, src


def _only_comments(text: str) -> bool:
    return all(not line.strip() or line.lstrip().startswith(";") for line in text.splitlines())


def _read_form(src: Source, start: int) -> tuple[SList, int]:
    """Read the list that opens at ``start``; returns it and the offset after its ``)``."""
    stack: list[SList] = []
    for m in _TOKEN.finditer(src.text, start):
        tok = m.group()
        c = tok[0]
        if c == "(":
            check()  # a run's time and memory limits hold while a huge file is read
            node = SList()
            node.pos = m.start()
            if stack:
                stack[-1].append(node)
            stack.append(node)
        elif c == ")":
            done = stack.pop()
            if not stack:
                return done, m.end()
        elif c != ";":
            sym = Sym(tok.lower())
            sym.pos = m.start()
            stack[-1].append(sym)
    raise _unclosed(src, start, stack)


def _unclosed(src: Source, start: int, stack: list[SList]) -> PDDLError:
    """Blame the list whose ``(`` is most likely the unclosed one.

    A missing ``)`` makes every later ``)`` close one level too high, so the innermost list
    still open at the end is seldom the culprit.  Structure tells first (an atom holding a
    list, a section or an action keyword inside some other list), then indentation.
    """
    pos = _structural_suspect(src, start)
    if pos is None:
        suspect = _first_absorbing(src, stack[0]) or stack[-1]
        pos = suspect.pos
    return src.error(pos, "unbalanced parentheses: this '(' is probably never closed "
                          f"({len(stack)} still open at the end of the file)")


_ACTION_KEYWORDS = {":parameters", ":precondition", ":effect"}
#: Heads of lists that may hold lists; any other name heads an atom, which holds only terms.
_COMPOUND_HEADS = {"define", "and", "or", "not", "imply", "forall", "exists", "when", "either", "=", "increase",
                   "decrease", "assign", "scale-up", "scale-down", "<", ">", "<=", ">=", "+", "-", "*", "/", "preference"}


def _structural_suspect(src: Source, start: int) -> int | None:
    """Where structure shows an unclosed list: an atom ``(p ...`` holding a list, a
    ``(:section`` that is not a child of the ``define``, or an action keyword that is not a
    child of its ``(:action``.  The offset of the ``(`` to blame, or ``None``."""
    stack: list[list] = []  # [offset of '(', head symbol or None]
    for m in _TOKEN.finditer(src.text, start):
        tok = m.group()
        if tok == "(":
            head = stack[-1][1] if stack else None
            if head is not None and head[0] not in ":?" and head not in _COMPOUND_HEADS:
                return stack[-1][0]
            stack.append([m.start(), None])
        elif tok == ")":
            if len(stack) <= 1:
                return None
            stack.pop()
        elif not tok.startswith(";"):
            tok = tok.lower()
            top = stack[-1]
            if top[1] is None:
                top[1] = tok
                if tok.startswith(":") and len(stack) > 2:
                    return stack[-2][0]
            elif tok in _ACTION_KEYWORDS and top[1] != ":action" and any(head == ":action" for _, head in stack):
                return top[0]
    return None


def _first_absorbing(src: Source, nodes: list[Node]) -> SList | None:
    """The deepest list that seems to hold its own later siblings, searching ``nodes`` in order.

    Every ancestor of an unclosed list holds its later siblings too, so, once one such list
    is found, the search goes on inside it, among the children before the first swallowed one.
    """
    todo = [c for c in reversed(nodes) if isinstance(c, SList)]
    while todo:
        node = todo.pop()
        indent = _indent(src, node.pos)
        children = [c for c in node if isinstance(c, SList)]
        swallowed = next((i for i, c in enumerate(children) if _starts_line(src, c.pos) and _indent(src, c.pos) <= indent), None)
        if swallowed is not None:
            return _first_absorbing(src, children[:swallowed]) or node
        todo += reversed(children)
    return None


def _line_start(src: Source, pos: int) -> int:
    return src.text.rfind("\n", 0, pos) + 1


def _starts_line(src: Source, pos: int) -> bool:
    return not src.text[_line_start(src, pos):pos].strip()


def _indent(src: Source, pos: int) -> int:
    """The indentation (tabs expanded) of the line holding ``pos``."""
    blanks = _BLANKS.match(src.text, _line_start(src, pos))
    return len(blanks.group().expandtabs(8)) if blanks else 0


def _check_trailing(src: Source, start: int, end: int) -> None:
    """Refuse a ``)`` that matches nothing in the text after the form (up to another ``define``).

    Balanced prose such as "(see above)" after the form is fine.
    """
    depth = 0
    first = True
    for m in _TOKEN.finditer(src.text, end):
        tok = m.group()
        if tok.startswith(";"):
            continue
        if tok == "(":
            if _DEFINE.match(src.text, m.start()):
                return
            depth += 1
        elif tok == ")":
            depth -= 1
            if depth < 0:
                early = _early_close(src, start, end)
                if early is None and first:
                    raise src.error(m.start(), "unbalanced parentheses: stray ')' after the end of the (define ...) form")
                line, col = src.location(m.start())
                raise src.error(end - 1 if early is None else early, "unbalanced parentheses: this ')' closes its list "
                                f"too early, it seems (a stray ')' here or before it; the text has an unmatched ')' at {line}:{col})")
        first = False


def _early_close(src: Source, start: int, end: int) -> int | None:
    """The ``)`` after which the form stops making sense: the close of the section or action
    value before a list or keyword found where it cannot be (``None``: no such place)."""
    stack: list[list] = []  # [head, number of items, offset of the last child's ')']
    for m in _TOKEN.finditer(src.text, start, end):
        tok = m.group()
        if tok.startswith(";"):
            continue
        if tok == ")":
            stack.pop()
            if stack:
                stack[-1][2] = m.start()
            continue
        if stack:
            parent = stack[-1]
            parent[1] += 1
            head, count, previous_close = parent
            misplaced = (head == "define" and count > 2 and (tok != "(" or not _next_is_keyword(src, m.end()))) or (
                head == ":action" and count > 2 and count % 2 == 1 and not tok.startswith(":"))
            if misplaced and previous_close >= 0:
                return previous_close
        if tok == "(":
            stack.append([None, 0, -1])
        elif stack and stack[-1][0] is None:
            stack[-1][0] = tok.lower()
            stack[-1][1] = 1
    return None


def _next_is_keyword(src: Source, pos: int) -> bool:
    m = _TOKEN.search(src.text, pos)
    return m is not None and m.group().startswith(":")

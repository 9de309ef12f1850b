"""A located s-expression reader for PDDL text as people and language models write it.

It finds the ``(define ...)`` form inside any surrounding text (markdown code fences, prose),
skips ``;`` comments, lower-cases every symbol (PDDL is case-insensitive) and keeps the source
offset of every token, so that any later check can report ``file:line:col``.
"""

from __future__ import annotations

import bisect
import re

from sct_sdk.errors import PDDLError

_TOKEN = re.compile(r"[()]|;[^\n]*|[^\s();]+")
_DEFINE = re.compile(r"\(\s*define\b", re.IGNORECASE)
_HEADER = re.compile(r"\(\s*define\s*\(\s*(domain|problem)\b", re.IGNORECASE)
_BINARY = re.compile(r"[\x00-\x08\x0b\x0e-\x1f\x7f\ufffd]")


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
        what = "a replacement character (the file was not UTF-8)" if m.group() == "\ufffd" else f"control character {m.group()!r}"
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
    _check_trailing(src, end)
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
    raise _unclosed(src, stack)


def _unclosed(src: Source, stack: list[SList]) -> PDDLError:
    """Blame the list whose ``(`` is most likely the unclosed one.

    A missing ``)`` makes every later ``)`` close one level too high, so the innermost open
    list at the end of the file is seldom the culprit.  Indentation tells: the first list whose
    later siblings start at its own column or left of it, while it is still open, is the one.
    """
    suspect = stack[-1]
    for node in stack[1:]:
        col = src.location(node.pos)[1]
        for child in node:
            if isinstance(child, SList) and _starts_line(src, child.pos) and src.location(child.pos)[1] <= col:
                suspect = node
                break
        else:
            continue
        break
    depth = len(stack)
    return src.error(suspect, f"unbalanced parentheses: this '(' is never closed ({depth} still open at the end of the file)")


def _starts_line(src: Source, pos: int) -> bool:
    line_start = src.text.rfind("\n", 0, pos) + 1
    return not src.text[line_start:pos].strip()


def _check_trailing(src: Source, end: int) -> None:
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
                if first:
                    raise src.error(m.start(), "unbalanced parentheses: stray ')' after the end of the (define ...) form")
                line, col = src.location(m.start())
                raise src.error(end - 1, "unbalanced parentheses: the (define ...) form is closed here, but more "
                                f"PDDL follows up to an unmatched ')' at {line}:{col} (a stray ')' before this point?)")
        first = False

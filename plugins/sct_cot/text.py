"""Small text helpers shared by the writers: atom lists joined for prose."""

from __future__ import annotations

from typing import Iterable

from sct_sdk.model import Formula
from sct_sdk.listformat import format_formula


def join(items: Iterable[str]) -> str:
    """``a``, ``a and b``, ``a, b and c``."""
    items = list(items)
    if len(items) <= 1:
        return "".join(items)
    return ", ".join(items[:-1]) + " and " + items[-1]


def atoms(items: Iterable[Formula]) -> str:
    """Atoms (and ADL formulas) in list notation, joined for prose, in the given order."""
    return join(format_formula(a) for a in items) or "nothing"

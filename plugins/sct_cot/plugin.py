"""Hook implementations of the sct_cot plugin: the ``symbolic``, ``symbol-only`` and ``llm``
CoT writers."""

from __future__ import annotations

from sct_sdk import hookimpl

from .llm import LlmCotWriter
from .symbol_only import SymbolOnlyCotWriter
from .symbolic import SymbolicCotWriter


@hookimpl
def sct_register_cot_writers(register):
    register(SymbolicCotWriter())
    register(SymbolOnlyCotWriter())
    register(LlmCotWriter())

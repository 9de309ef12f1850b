"""Hook implementations of the sct_cot plugin: the ``symbolic``, ``symbol-only``, ``compact`` and
``llm`` CoT writers."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_cot_writers(sct, register):
    # imported when the writers are first asked for, not when the plugin loads
    from .compact import CompactCotWriter
    from .llm import LlmCotWriter
    from .symbol_only import SymbolOnlyCotWriter
    from .symbolic import SymbolicCotWriter

    register(SymbolicCotWriter())
    register(SymbolOnlyCotWriter())
    register(CompactCotWriter())
    register(LlmCotWriter(sct=sct))

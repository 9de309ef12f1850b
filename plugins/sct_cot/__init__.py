"""sct_cot: chain-of-thought writers that turn solved problems into training text (paper 4.2)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "plan_trace": "actions",
    "CotRejectedError": "llm",
    "LlmCotResult": "llm",
    "LlmCotWriter": "llm",
    "Sample": "llm",
    "stated_plan": "llm",
    "paraphrase_problem": "paraphrase",
    "template_setting": "paraphrase",
    "SymbolOnlyCotWriter": "symbol_only",
    "SymbolicCotWriter": "symbolic",
}

if TYPE_CHECKING:
    from .actions import plan_trace
    from .llm import CotRejectedError, LlmCotResult, LlmCotWriter, Sample, stated_plan
    from .paraphrase import paraphrase_problem, template_setting
    from .symbol_only import SymbolOnlyCotWriter
    from .symbolic import SymbolicCotWriter

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = [
    "CotRejectedError", "LlmCotResult", "LlmCotWriter", "Sample", "SymbolOnlyCotWriter", "SymbolicCotWriter",
    "paraphrase_problem", "plan_trace", "stated_plan", "template_setting",
]

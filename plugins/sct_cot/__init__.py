"""sct_cot: chain-of-thought writers that turn solved problems into training text (paper 4.2)."""

from .actions import plan_trace
from .llm import CotRejectedError, LlmCotResult, LlmCotWriter, Sample, stated_plan
from .paraphrase import paraphrase_problem, template_setting
from .symbol_only import SymbolOnlyCotWriter
from .symbolic import SymbolicCotWriter

__all__ = [
    "CotRejectedError", "LlmCotResult", "LlmCotWriter", "Sample", "SymbolOnlyCotWriter", "SymbolicCotWriter",
    "paraphrase_problem", "plan_trace", "stated_plan", "template_setting",
]

"""sct_eval: evaluate language models on planning suites (paper section 5, appendix B).

The paper's prompts, the last ``<FINAL>`` extracted, plans read in list or PDDL syntax and
validated; success rate, progress score, token cost and failure categories per suite and
overall; a Table-1-style comparison, JSON, CSV and plots.  See docs/eval.md.

    from sct_sdk import Sct
    from sct_eval import Method, evaluate

    result = evaluate(Sct(), ["openai/gpt-4o"], ["bw-classic"], [Method("direct")], "evals/gpt4o", n=20)
    result.summary["runs"][0]["overall"]["success_rate"]
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "COT_INSTRUCTION": "methods",
    "METHODS": "methods",
    "Method": "methods",
    "DEFAULT_MAX_TOKENS": "runner",
    "EvalOptions": "runner",
    "EvalResult": "runner",
    "Run": "runner",
    "evaluate": "runner",
    "resolve_models": "runner",
    "FAILURE_CATEGORIES": "scoring",
    "Verdict": "scoring",
    "score_completion": "scoring",
    "PAPER_SUITES": "sources",
    "EvalTask": "sources",
    "load_tasks": "sources",
    "summarize": "summary",
}

if TYPE_CHECKING:
    from .methods import COT_INSTRUCTION, METHODS, Method
    from .runner import DEFAULT_MAX_TOKENS, EvalOptions, EvalResult, Run, evaluate, resolve_models
    from .scoring import FAILURE_CATEGORIES, Verdict, score_completion
    from .sources import PAPER_SUITES, EvalTask, load_tasks
    from .summary import summarize

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = [
    "COT_INSTRUCTION", "DEFAULT_MAX_TOKENS", "EvalOptions", "EvalResult", "EvalTask", "FAILURE_CATEGORIES", "METHODS",
    "Method", "PAPER_SUITES", "Run", "Verdict", "evaluate", "load_tasks", "resolve_models", "score_completion",
    "summarize",
]

"""sct_eval: evaluate language models on planning suites (paper section 5, appendix B).

The paper's prompts, the last ``<FINAL>`` extracted, plans read in list or PDDL syntax and
validated; success rate, progress score, token cost and failure categories per suite and
overall; a Table-1-style comparison, JSON, CSV and plots.  See docs/eval.md.

    from sct_sdk import Sct
    from sct_eval import Method, evaluate

    result = evaluate(Sct(), ["openai/gpt-4o"], ["bw-classic"], [Method("direct")], "evals/gpt4o", n=20)
    result.summary["runs"][0]["overall"]["success_rate"]
"""

from .methods import COT_INSTRUCTION, METHODS, Method
from .runner import DEFAULT_MAX_TOKENS, EvalOptions, EvalResult, Run, evaluate, resolve_models
from .scoring import FAILURE_CATEGORIES, Verdict, score_completion
from .sources import PAPER_SUITES, EvalTask, load_tasks
from .summary import summarize

__all__ = [
    "COT_INSTRUCTION", "DEFAULT_MAX_TOKENS", "EvalOptions", "EvalResult", "EvalTask", "FAILURE_CATEGORIES", "METHODS",
    "Method", "PAPER_SUITES", "Run", "Verdict", "evaluate", "load_tasks", "resolve_models", "score_completion",
    "summarize",
]

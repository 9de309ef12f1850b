"""sct_induce: LLM domain induction with validation, feedback repair and hill-climbing pruning."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "Demonstration": "demos",
    "InductionInput": "demos",
    "InputError": "demos",
    "TestProblem": "demos",
    "load_input": "demos",
    "InductionFailed": "loop",
    "InductionOptions": "loop",
    "InductionResult": "loop",
    "Iteration": "loop",
    "induce": "loop",
    "build_problem": "problems",
}

if TYPE_CHECKING:
    from .demos import Demonstration, InductionInput, InputError, TestProblem, load_input
    from .loop import InductionFailed, InductionOptions, InductionResult, Iteration, induce
    from .problems import build_problem

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["Demonstration", "InductionFailed", "InductionInput", "InductionOptions", "InductionResult",
           "InputError", "Iteration", "TestProblem", "build_problem", "induce", "load_input"]

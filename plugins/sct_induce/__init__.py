"""sct_induce: LLM domain induction with validation, feedback repair and hill-climbing pruning."""

from .demos import Demonstration, InductionInput, InputError, TestProblem, load_input
from .loop import InductionFailed, InductionOptions, InductionResult, Iteration, induce

__all__ = ["Demonstration", "InductionFailed", "InductionInput", "InductionOptions", "InductionResult",
           "InputError", "Iteration", "TestProblem", "induce", "load_input"]

"""sct_induce: LLM domain induction with validation, feedback repair and hill-climbing pruning."""

from .demos import Demonstration, InductionInput, InputError, TestProblem, load_input
from .loop import InductionFailed, InductionOptions, InductionResult, Iteration, induce
from .problems import build_problem

__all__ = ["Demonstration", "InductionFailed", "InductionInput", "InductionOptions", "InductionResult",
           "InputError", "Iteration", "TestProblem", "build_problem", "induce", "load_input"]

"""Grounding: compile a lifted :class:`~sct_sdk.model.Task` once into integer bitsets.

``compile_task(task)`` grounds by relaxed reachability and returns a :class:`CompiledTask`;
:class:`SuccessorGenerator` lists the operators applicable in a bitset state.
"""

from .compile import compile_task
from .compiled import CompiledTask
from .successors import SuccessorGenerator

__all__ = ["CompiledTask", "SuccessorGenerator", "compile_task"]

"""sct_validator: the built-in plan validator (PDDL semantics, compiled per task)."""

from .plugin import SctValidator
from .validator import ForcedReplay, PlanValidator

__all__ = ["ForcedReplay", "PlanValidator", "SctValidator"]

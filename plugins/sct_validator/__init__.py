"""sct_validator: the built-in plan validator (PDDL semantics, compiled per task)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "SctValidator": "plugin",
    "ForcedReplay": "validator",
    "PlanValidator": "validator",
}

if TYPE_CHECKING:
    from .plugin import SctValidator
    from .validator import ForcedReplay, PlanValidator

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["ForcedReplay", "PlanValidator", "SctValidator"]

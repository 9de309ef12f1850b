"""Built-in agent tools (the planner, the validator, task exploration as LLM-callable functions),
the tool loop ``run_agent`` and ``sct mcp``."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "STOPS": "agent",
    "AgentLimits": "agent",
    "AgentRun": "agent",
    "ToolCallRecord": "agent",
    "run_agent": "agent",
}

if TYPE_CHECKING:
    from .agent import STOPS, AgentLimits, AgentRun, ToolCallRecord, run_agent

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["STOPS", "AgentLimits", "AgentRun", "ToolCallRecord", "run_agent"]

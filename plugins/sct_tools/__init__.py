"""Built-in agent tools (the planner, the validator, task exploration as LLM-callable functions),
the tool loop ``run_agent`` and ``sct mcp``."""

from .agent import STOPS, AgentLimits, AgentRun, ToolCallRecord, run_agent

__all__ = ["STOPS", "AgentLimits", "AgentRun", "ToolCallRecord", "run_agent"]

"""Hook implementations of the sct_tools plugin: the agent tools (built in ``sct_tools.builtin``
when the tools are first asked for) and ``sct mcp``."""

from __future__ import annotations

from typing import Any

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command

#: names that lived here before the tool builders moved to ``builtin`` (imported on first use)
_BUILDERS = {"solve_tool", "validate_tool", "applicable_tool", "simulate_tool", "describe_tool", "domain_json",
             "perceive_tool", "execute_tool"}


def __getattr__(name: str) -> Any:
    if name in _BUILDERS:
        from . import builtin

        return getattr(builtin, name)
    raise AttributeError(f"module 'sct_tools.plugin' has no attribute '{name}'")


@hookimpl
def sct_register_tools(sct, register):
    from .builtin import applicable_tool, describe_tool, execute_tool, perceive_tool, simulate_tool, solve_tool, validate_tool

    for build in (solve_tool, validate_tool, applicable_tool, simulate_tool, describe_tool):
        register(build(sct))
    if len(sct.perception_backends):
        register(perceive_tool(sct))
    if len(sct.robot_backends):
        register(execute_tool(sct))


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "mcp", "sct_tools.mcp_command:mcp_command", "Serve sct's tools (solve_pddl, validate_plan, ...) over MCP."))

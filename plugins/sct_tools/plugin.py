"""Expose solving and validation as ``Tool``s (OpenAI/litellm schema, MCP, plain callable)."""

from __future__ import annotations

from typing import Any

from sct_sdk import hookimpl
from sct_sdk.host import Sct
from sct_sdk.model import Task
from sct_sdk.tools import Tool

_PDDL_ARGS = {
    "domain": {"type": "string", "description": "The PDDL domain, as text."},
    "problem": {"type": "string", "description": "The PDDL problem, as text."},
}


def _task(sct: Sct, domain: str, problem: str) -> Task:
    parsed = sct.parse_domain(domain, "domain.pddl")
    return Task(parsed, sct.parse_problem(problem, parsed, "problem.pddl"))


def solve_tool(sct: Sct) -> Tool:
    """A tool that plans: PDDL in, plan (IPC syntax) out."""

    def solve_pddl(domain: str, problem: str, optimal: bool = False, timeout_s: float = 30.0) -> dict[str, Any]:
        result = sct.solve(_task(sct, domain, problem), optimal=optimal, timeout_s=timeout_s)
        plan = [str(s) for s in result.plan] if result.plan is not None else None
        return {"status": result.status.value, "plan": plan, "cost": result.cost, "message": result.message}

    return Tool(
        name="solve_pddl",
        description="Find a plan for a PDDL planning problem with sct's planner.",
        parameters={
            "type": "object",
            "properties": {
                **_PDDL_ARGS,
                "optimal": {"type": "boolean", "description": "Require a plan of minimal cost."},
                "timeout_s": {"type": "number", "description": "Time limit in seconds."},
            },
            "required": ["domain", "problem"],
        },
        function=solve_pddl,
    )


def validate_tool(sct: Sct) -> Tool:
    """A tool that checks a plan and says which step fails and why."""

    def validate_plan(domain: str, problem: str, plan: str) -> dict[str, Any]:
        task = _task(sct, domain, problem)
        return sct.validate(task, sct.parse_plan(plan, task)).to_dict()

    return Tool(
        name="validate_plan",
        description=(
            "Validate a plan for a PDDL problem: reports the first invalid step with the unsatisfied "
            "preconditions, the goals still missing, and the progress score."
        ),
        parameters={
            "type": "object",
            "properties": {
                **_PDDL_ARGS,
                "plan": {"type": "string", "description": "The plan: IPC lines, list format, or <FINAL>...</FINAL>."},
            },
            "required": ["domain", "problem", "plan"],
        },
        function=validate_plan,
    )


@hookimpl
def sct_register_tools(sct, register):
    register(solve_tool(sct))
    register(validate_tool(sct))

"""The built-in agent tools solve and validate through the registered plugins."""

from __future__ import annotations

import json

from .conftest import IPC_CORPUS

DOMAIN = (IPC_CORPUS / "blocks/domain.pddl").read_text()
PROBLEM = (IPC_CORPUS / "blocks/probBLOCKS-4-2.pddl").read_text()


def test_solve_tool_returns_a_plan_the_validate_tool_accepts(sct):
    solved = sct.tools.get("solve_pddl")(domain=DOMAIN, problem=PROBLEM, optimal=True)
    assert solved["status"] == "solved" and len(solved["plan"]) == 6
    verdict = json.loads(sct.tools.get("validate_plan").call_json(
        json.dumps({"domain": DOMAIN, "problem": PROBLEM, "plan": "\n".join(solved["plan"])})))
    assert verdict["success"] is True


def test_validate_tool_names_the_failing_step(sct):
    verdict = sct.tools.get("validate_plan")(domain=DOMAIN, problem=PROBLEM, plan="(pick-up b)")
    assert verdict["success"] is False
    assert verdict["first_failure"]["index"] == 0
    assert verdict["first_failure"]["unsatisfied"] == ["(clear b)"]


def test_tool_schemas_are_valid_openai_functions(sct):
    for tool in sct.tools:
        schema = tool.openai_schema()
        assert schema["type"] == "function"
        params = schema["function"]["parameters"]
        assert set(params["required"]) <= set(params["properties"])

"""``sct_sdk.tools.Tool``: one definition, three faces (OpenAI/litellm schema, MCP tool, callable)."""

from __future__ import annotations

import dataclasses
import json

import pytest

from sct_sdk.tools import Tool

PARAMETERS = {
    "type": "object",
    "properties": {
        "plan": {"type": "array", "items": {"type": "string"}, "description": "Steps, one '(action ...)' each."},
        "limit": {"type": "integer", "description": "Keep at most this many steps."},
    },
    "required": ["plan"],
}


def shorten(plan: list[str], limit: int = 2) -> dict:
    return {"steps": plan[:limit], "dropped": max(0, len(plan) - limit)}


TOOL = Tool(name="shorten_plan", description="Cut a plan to its first steps.", parameters=PARAMETERS,
            function=shorten)


def test_openai_schema_is_a_chat_completions_function_tool():
    assert TOOL.openai_schema() == {
        "type": "function",
        "function": {"name": "shorten_plan", "description": "Cut a plan to its first steps.",
                     "parameters": PARAMETERS},
    }


def test_mcp_schema_is_a_tools_list_entry():
    assert TOOL.mcp_schema() == {
        "name": "shorten_plan", "description": "Cut a plan to its first steps.", "inputSchema": PARAMETERS}


def test_schemas_are_json_serialisable():
    for schema in (TOOL.openai_schema(), TOOL.mcp_schema()):
        assert json.loads(json.dumps(schema)) == schema


def test_tool_is_a_plain_callable_with_keyword_arguments():
    assert TOOL(plan=["(a)", "(b)", "(c)"]) == {"steps": ["(a)", "(b)"], "dropped": 1}
    assert TOOL(plan=["(a)", "(b)", "(c)"], limit=5) == {"steps": ["(a)", "(b)", "(c)"], "dropped": 0}


def test_call_json_round_trips_a_model_tool_call():
    """A model's arguments arrive as a JSON string; the result goes back as JSON text."""
    arguments = json.dumps({"plan": ["(pick-up a)", "(stack a b)", "(pick-up c)"], "limit": 1})
    result = TOOL.call_json(arguments)
    assert isinstance(result, str)
    assert json.loads(result) == {"steps": ["(pick-up a)"], "dropped": 2}


def test_call_json_accepts_already_decoded_arguments():
    assert json.loads(TOOL.call_json({"plan": ["(a)"]})) == {"steps": ["(a)"], "dropped": 0}


def test_call_json_rejects_malformed_arguments():
    with pytest.raises(json.JSONDecodeError):
        TOOL.call_json('{"plan": [')
    with pytest.raises(TypeError, match="unexpected keyword argument 'steps'"):
        TOOL.call_json('{"plan": [], "steps": 3}')


def test_call_json_rejects_a_result_that_is_not_json():
    odd = Tool("odd", "Returns a set.", {"type": "object", "properties": {}}, lambda: {1, 2})
    with pytest.raises(TypeError, match="not JSON serializable"):
        odd.call_json("{}")


def test_tool_is_immutable():
    with pytest.raises(dataclasses.FrozenInstanceError):
        TOOL.name = "other"  # type: ignore[misc]

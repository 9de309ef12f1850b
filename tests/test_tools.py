"""``sct_sdk.tools.Tool``: one definition, three faces (OpenAI/litellm schema, MCP tool, callable)."""

from __future__ import annotations

import dataclasses
import json

import pytest

from sct_sdk.errors import PDDLError, PlanFormatError, SctError, UnknownComponentError
from sct_sdk.tools import Tool, ToolError, unknown_tool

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


# --- Tool.from_function, as_function, invoke -----------------------------------------------------
def pick(blocks: list[str], where: dict, grid: list[list[str]] | None = None, count: int = 1,
         weight: float = 0.5, strict: bool = False, label: str | int = "x") -> dict:
    """Pick blocks from a table.

    A second paragraph that belongs to the description.

    Args:
        blocks: The blocks to pick,
            in order.
        where (dict): Where they are.
        grid: The table as rows.
        count: How many to pick.
        weight: The weight.
        strict: Fail on a missing block.
        label: A label.

    Returns:
        What was picked.
    """
    return {"picked": blocks[:count]}


def test_from_function_reads_the_schema_off_hints_and_the_docstring():
    tool = Tool.from_function(pick)
    assert tool.name == "pick"
    assert tool.description == "Pick blocks from a table.\n\nA second paragraph that belongs to the description."
    assert tool.parameters == {
        "type": "object",
        "properties": {
            "blocks": {"type": "array", "items": {"type": "string"}, "description": "The blocks to pick, in order."},
            "where": {"type": "object", "description": "Where they are."},
            "grid": {"type": "array", "items": {"type": "array", "items": {"type": "string"}}, "nullable": True,
                     "description": "The table as rows."},
            "count": {"type": "integer", "description": "How many to pick."},
            "weight": {"type": "number", "description": "The weight."},
            "strict": {"type": "boolean", "description": "Fail on a missing block."},
            "label": {"type": ["integer", "string"], "description": "A label."},
        },
        "required": ["blocks", "where"],
    }
    assert tool(blocks=["a", "b"], where={}) == {"picked": ["a"]}


def test_from_function_takes_a_name_and_description():
    tool = Tool.from_function(pick, name="grab", description="Grab.")
    assert (tool.name, tool.description) == ("grab", "Grab.")


def test_from_function_refuses_undocumented_or_unhinted_parameters():
    def bare(x):
        """No args.

        Args:
            x: An x.
        """

    def undocumented(x: int) -> None:
        """No args section."""

    with pytest.raises(TypeError, match="'x' has no type hint"):
        Tool.from_function(bare)
    with pytest.raises(TypeError, match="'x' has no description"):
        Tool.from_function(undocumented)


@pytest.mark.parametrize("tool", [TOOL, Tool.from_function(pick)], ids=["hand-written", "from_function"])
def test_as_function_gives_transformers_the_same_schema(tool):
    get_json_schema = pytest.importorskip("transformers.utils").get_json_schema

    function = tool.as_function()
    assert function.__name__ == tool.name
    assert get_json_schema(function) == tool.openai_schema()


def test_as_function_calls_the_tool():
    assert TOOL.as_function()(plan=["(a)", "(b)", "(c)"]) == {"steps": ["(a)", "(b)"], "dropped": 1}


def test_as_function_keeps_the_function_defaults():
    signature = Tool.from_function(pick).as_function().__signature__
    assert signature.parameters["count"].default == 1
    assert signature.parameters["blocks"].default is signature.empty


def test_invoke_returns_the_value():
    result = TOOL.invoke('{"plan": ["(a)", "(b)", "(c)"]}')
    assert result.ok and result.error is None
    assert result.to_json() == {"steps": ["(a)", "(b)"], "dropped": 1}
    assert json.loads(result.text()) == result.to_json()
    assert TOOL.invoke({"plan": ["(a)"], "limit": 1}).value == {"steps": ["(a)"], "dropped": 0}


def test_invoke_accepts_null_for_an_optional_argument_and_no_arguments():
    assert Tool.from_function(pick).invoke({"blocks": ["a"], "where": {}, "grid": None}).ok
    empty = Tool("empty", "Nothing.", {"type": "object", "properties": {}}, list)
    assert empty.invoke(None).value == [] and empty.invoke("{}").value == []


@pytest.mark.parametrize("arguments, message, where", [
    ('{"plan": [', "not JSON", None),
    ("[1, 2]", "must be a JSON object, not list", None),
    ("{}", "'plan' is a required property", "$"),
    ({"plan": "(a)"}, "'(a)' is not of type 'array'", "$.plan"),
    ({"plan": ["(a)", 7]}, "7 is not of type 'string'", "$.plan[1]"),
    ({"plan": [], "limit": 1.5}, "1.5 is not of type 'integer'", "$.limit"),
    ({"plan": [], "steps": 3}, "'steps' was unexpected", "$"),
])
def test_invoke_reports_bad_arguments(arguments, message, where):
    result = TOOL.invoke(arguments)
    assert not result.ok and result.error.kind == "bad-arguments"
    assert message in result.error.message and result.error.where == where
    assert result.to_json() == {"error": {"kind": "bad-arguments", "message": result.error.message, "where": where}}


@pytest.mark.parametrize("error, kind, where", [
    (PDDLError("unknown predicate 'onn'", "domain.pddl", 3, 7), "pddl", "domain.pddl:3:7"),
    (PlanFormatError("line 2: expected one '(action arg ...)'"), "plan-format", None),
    (UnknownComponentError("unknown planner 'x' (available: gbfs)"), "unknown-component", None),
    (SctError("no installed plugin parses PDDL domains"), "internal", None),
    (ZeroDivisionError("division by zero"), "internal", None),
])
def test_invoke_maps_exceptions_to_error_kinds(error, kind, where):
    def fail():
        raise error

    result = Tool("fail", "Fails.", {"type": "object", "properties": {}}, fail).invoke("{}")
    assert (result.ok, result.error.kind, result.error.where) == (False, kind, where)
    expected = error.message if isinstance(error, PDDLError) else str(error)
    assert expected in result.error.message
    if isinstance(error, ZeroDivisionError):
        assert result.error.message == "ZeroDivisionError: division by zero"


def test_invoke_reports_a_result_that_is_not_json_as_internal():
    odd = Tool("odd", "Returns a set.", {"type": "object", "properties": {}}, lambda: {1, 2})
    result = odd.invoke("{}")
    assert result.error.kind == "internal" and "not JSON serializable" in result.error.message
    json.loads(result.text())


def test_unknown_tool_lists_the_known_names():
    result = unknown_tool("solve", ["validate_plan", "solve_pddl"])
    assert result.error == ToolError("unknown-tool", "no tool named 'solve' (known tools: solve_pddl, validate_plan)")
    assert json.loads(result.text())["error"]["kind"] == "unknown-tool"

"""A JSON plan format: ``{"plan": [["unstack", "b", "c"], "(put-down b)", {"action": ..., "args": [...]}]}``."""

from __future__ import annotations

import json

from sct_sdk.errors import PlanFormatError
from sct_sdk.model import Plan, Step


def read_json_plan(text: str) -> Plan | None:
    """The plan in ``text``, or ``None`` when ``text`` is not a JSON object with a ``plan`` list."""
    try:
        data = json.loads(text)
    except ValueError:
        return None
    if not isinstance(data, dict) or "plan" not in data:
        return None
    if not isinstance(data["plan"], list):
        raise PlanFormatError("JSON plan: 'plan' must be a list of steps")
    return Plan(tuple(_step(item, i) for i, item in enumerate(data["plan"])))


def write_json_plan(plan: Plan) -> str:
    """``plan`` in the JSON format, one step per ``[name, arg, ...]`` list."""
    return json.dumps({"plan": [step.as_list() for step in plan]})


def _step(item: object, index: int) -> Step:
    """One step from a list, a PDDL string or an object with ``action`` and ``args``."""
    if isinstance(item, str):
        words = item.strip().strip("()").split()
    elif isinstance(item, list):
        words = item
    elif isinstance(item, dict) and "action" in item:
        words = [item["action"], *item.get("args", [])]
    else:
        words = []
    if not words or not isinstance(words[0], str) or not all(_is_name(w) for w in words):
        raise PlanFormatError(f"JSON plan: step {index} is not an action with object arguments: {item!r}")
    return Step(words[0].lower(), tuple(str(w).lower() for w in words[1:]))


def _is_name(word: object) -> bool:
    """A non-empty string, or an integer object name as in the paper's list format."""
    return (isinstance(word, str) and word != "") or (isinstance(word, int) and not isinstance(word, bool))

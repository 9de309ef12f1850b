"""Tool calls in generated text, in the ``<tool_call>{"name": ..., "arguments": {...}}</tool_call>``
form that Hermes-style chat templates (Qwen2.5, Qwen3, ...) teach their models."""

from __future__ import annotations

import json
import re
import uuid
from typing import Any

TOOL_CALL = re.compile(r"<tool_call>\s*(.*?)\s*</tool_call>", re.DOTALL)


def parse_tool_calls(text: str) -> tuple[str, list[dict[str, Any]]]:
    """Split generated ``text`` into its plain content and OpenAI-style ``tool_calls``.

    A ``<tool_call>`` block whose body is not a JSON object with a ``name`` stays in the content.
    """
    calls: list[dict[str, Any]] = []

    def take(match: re.Match[str]) -> str:
        try:
            body = json.loads(match.group(1))
        except ValueError:
            return match.group(0)
        if not isinstance(body, dict) or not isinstance(body.get("name"), str):
            return match.group(0)
        arguments = body.get("arguments", body.get("parameters", {}))
        calls.append(
            {
                "id": f"call_{uuid.uuid4().hex[:24]}",
                "type": "function",
                "function": {
                    "name": body["name"],
                    "arguments": arguments if isinstance(arguments, str) else json.dumps(arguments),
                },
            }
        )
        return ""

    content = TOOL_CALL.sub(take, text)
    return (content.strip() if calls else content), calls

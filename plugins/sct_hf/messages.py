"""OpenAI-style chat messages, checked and put in the form Hugging Face chat templates expect."""

from __future__ import annotations

import json
from typing import Any

from sct_sdk.errors import SctError

ROLES = ("system", "developer", "user", "assistant", "tool")


class ChatRequestError(SctError):
    """A chat request a local model cannot serve (bad message or option, prompt too long);
    ``param`` names the request field at fault and ``code`` is OpenAI's error code, when known."""

    def __init__(self, message: str, *, param: str | None = None, code: str | None = None):
        super().__init__(message)
        self.param, self.code = param, code


def template_messages(messages: list[Any]) -> list[dict[str, Any]]:
    """Copies of ``messages`` for a chat template: text parts joined into one string, tool-call
    arguments as dicts; a malformed message is a ``ChatRequestError`` naming it."""
    if not messages:
        raise ChatRequestError("messages must not be empty")
    return [_template_message(i, message) for i, message in enumerate(messages)]


def _template_message(index: int, message: Any) -> dict[str, Any]:
    if not isinstance(message, dict) or message.get("role") not in ROLES:
        raise ChatRequestError(f"messages[{index}] needs a 'role', one of {', '.join(ROLES)}",
                               param=f"messages[{index}]")
    converted = dict(message)
    content = message.get("content")
    if isinstance(content, list):
        if not all(isinstance(p, dict) and p.get("type") == "text" and isinstance(p.get("text"), str) for p in content):
            raise ChatRequestError(f"messages[{index}]: only text content parts are supported")
        converted["content"] = "".join(part["text"] for part in content)
    elif content is not None and not isinstance(content, str):
        raise ChatRequestError(f"messages[{index}]: 'content' must be a string, a list of text parts, or null")
    calls = message.get("tool_calls")
    if calls:
        if not isinstance(calls, list):
            raise ChatRequestError(f"messages[{index}].tool_calls must be a list",
                                   param=f"messages[{index}].tool_calls")
        converted["tool_calls"] = [_template_call(f"messages[{index}].tool_calls[{i}]", call)
                                   for i, call in enumerate(calls)]
    return converted


def _template_call(where: str, call: Any) -> dict[str, Any]:
    function = call.get("function") if isinstance(call, dict) else None
    if not (isinstance(function, dict) and isinstance(function.get("name"), str) and function["name"]):
        raise ChatRequestError(f"{where} needs a 'function' with a 'name'", param=where)
    function = dict(function)
    arguments = function.get("arguments")
    if isinstance(arguments, str):
        try:
            function["arguments"] = json.loads(arguments)
        except ValueError:
            pass  # a model's malformed arguments are shown to it as they were
    return {**call, "function": function}

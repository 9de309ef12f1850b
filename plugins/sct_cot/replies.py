"""Reading OpenAI/litellm-style chat responses (dicts or litellm's response objects)."""

from __future__ import annotations

from typing import Any

from sct_sdk.errors import SctError


def _field(obj: Any, name: str) -> Any:
    try:
        return obj[name]
    except (TypeError, KeyError):
        return getattr(obj, name, None)


def reply_texts(response: Any) -> list[str]:
    """The text of every choice in a chat response."""
    choices = _field(response, "choices")
    if not choices:
        raise SctError(f"the model's response has no choices: {str(response)[:200]}")
    texts = []
    for choice in choices:
        message = _field(choice, "message")
        content = _field(message, "content") if message is not None else None
        texts.append(content if isinstance(content, str) else "")
    return texts

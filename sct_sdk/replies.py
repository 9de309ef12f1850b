"""Reading OpenAI-style chat completions: plain mappings (a server's JSON, a cache) or response
objects (litellm's ``ModelResponse``, a local model's dataclasses)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from .errors import SctError


def field(obj: Any, name: str) -> Any:
    """``obj[name]`` of a mapping, ``obj.name`` of anything else; ``None`` when absent (or ``obj`` is ``None``)."""
    if isinstance(obj, Mapping):
        return obj.get(name)
    return getattr(obj, name, None)


def reply_texts(response: Any) -> list[str]:
    """The text of every choice in a chat completion (``""`` for a choice without text)."""
    choices = field(response, "choices")
    if not choices:
        raise SctError(f"the model's response has no choices: {str(response)[:200]}")
    texts = []
    for choice in choices:
        content = field(field(choice, "message"), "content")
        texts.append(content if isinstance(content, str) else "")
    return texts

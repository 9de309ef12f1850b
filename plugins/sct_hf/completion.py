"""OpenAI chat-completion objects, readable both as mappings and by attribute (as litellm's)."""

from __future__ import annotations

import time
import uuid
from typing import Any


class OpenAIObject(dict):
    """A JSON object of the OpenAI API: ``obj["choices"]`` and ``obj.choices`` both work."""

    def __getattr__(self, name: str) -> Any:
        try:
            return self[name]
        except KeyError:
            raise AttributeError(name) from None


def wrap(value: Any) -> Any:
    """``value`` with every nested dict turned into an ``OpenAIObject``."""
    if isinstance(value, dict):
        return OpenAIObject({key: wrap(item) for key, item in value.items()})
    if isinstance(value, list):
        return [wrap(item) for item in value]
    return value


def chat_completion(model: str, choices: list[dict], prompt_tokens: int, completion_tokens: int) -> OpenAIObject:
    """A ``chat.completion`` object with usage counts."""
    return wrap(
        {
            "id": f"chatcmpl-{uuid.uuid4().hex}",
            "object": "chat.completion",
            "created": int(time.time()),
            "model": model,
            "choices": choices,
            "usage": {
                "prompt_tokens": prompt_tokens,
                "completion_tokens": completion_tokens,
                "total_tokens": prompt_tokens + completion_tokens,
            },
        }
    )


def completion_chunk(completion_id: str, created: int, model: str, choices: list[dict],
                     usage: dict[str, int] | None = None, with_usage: bool = False) -> dict[str, Any]:
    """A ``chat.completion.chunk`` of a streamed reply; ``with_usage``: it carries a ``usage``
    field (``None`` but in the last chunk), as OpenAI's do when usage is asked for."""
    chunk: dict[str, Any] = {"id": completion_id, "object": "chat.completion.chunk", "created": created,
                             "model": model, "choices": choices}
    if with_usage:
        chunk["usage"] = usage
    return chunk

"""A reply streamed as server-sent events in OpenAI's chunk format: a chunk with each
choice's role, chunks of content as it is generated, each choice's tool calls and
``finish_reason`` at the end (with ``logprobs`` asked for, that chunk carries the choice's
``logprobs.content``, every token's: they are computed from the logits once the row ends), a
``usage`` chunk when ``stream_options.include_usage``, and ``data: [DONE]``."""

from __future__ import annotations

import asyncio
import json
import time
import uuid
from collections.abc import AsyncIterator
from typing import TYPE_CHECKING, Any

from .completion import completion_chunk

if TYPE_CHECKING:
    from .batching import Batcher
    from .local import Prompt


def _event(data: Any) -> bytes:
    return f"data: {json.dumps(data)}\n\n".encode()


async def stream_reply(batcher: "Batcher", prompt: "Prompt", options: dict[str, Any],
                       include_usage: bool) -> AsyncIterator[bytes]:
    """The events of the reply to ``prompt`` (generated with ``options``).  Closing the
    iterator (the client went away) cancels the request: its rows end in the running batch."""
    n = options.get("n") or 1
    completion_id, created, name = f"chatcmpl-{uuid.uuid4().hex}", int(time.time()), batcher.model.name

    def chunk(choices: list[dict], usage: dict[str, int] | None = None) -> bytes:
        return _event(completion_chunk(completion_id, created, name, choices, usage, include_usage))

    def delta(index: int, content: dict[str, Any], finish: str | None = None,
              logprobs: dict[str, Any] | None = None) -> dict[str, Any]:
        return {"index": index, "delta": content, "logprobs": logprobs, "finish_reason": finish}

    def last(choice: dict[str, Any], sent: str) -> bytes:
        """The end of one choice: the rest of its content, its tool calls, its ``finish_reason``
        (and its log-probabilities)."""
        message, out = choice["message"], b""
        content = message.get("content") or ""
        if content.startswith(sent) and len(content) > len(sent):
            out += chunk([delta(choice["index"], {"content": content[len(sent):]})])
        calls = [{"index": k, **call} for k, call in enumerate(message.get("tool_calls") or [])]
        if calls:
            out += chunk([delta(choice["index"], {"tool_calls": calls})])
        return out + chunk([delta(choice["index"], {}, choice["finish_reason"], choice.get("logprobs"))])

    deltas: asyncio.Queue[tuple[int, str]] = asyncio.Queue()
    reply = asyncio.ensure_future(batcher.generate(prompt, on_text=lambda i, d: deltas.put_nowait((i, d)), **options))
    getter: asyncio.Future | None = None
    sent = [""] * n
    try:
        yield chunk([delta(i, {"role": "assistant", "content": ""}) for i in range(n)])
        while not (reply.done() and deltas.empty()):
            getter = asyncio.ensure_future(deltas.get())
            await asyncio.wait({getter, reply}, return_when=asyncio.FIRST_COMPLETED)
            if not getter.done():
                getter.cancel()
                continue
            events = []
            for index, text in [getter.result(), *(deltas.get_nowait() for _ in range(deltas.qsize()))]:
                sent[index] += text
                events.append(chunk([delta(index, {"content": text})]))
            yield b"".join(events)  # what arrived together goes out in one write
        try:
            result = reply.result()
        except Exception as exc:  # the request failed after the stream began: an error event
            yield _event({"error": {"message": str(exc), "type": "server_error", "param": None, "code": None}})
            return
        for choice in result["choices"]:
            yield last(choice, sent[choice["index"]])
        if include_usage:
            yield chunk([], dict(result["usage"]))
        yield b"data: [DONE]\n\n"
    finally:
        for task in (getter, reply):
            if task is not None:
                task.cancel()

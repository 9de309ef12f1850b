"""The tool loop: a model answers, may call tools, reads their results, and answers again.

``run_agent(model, messages, tools, limits)`` sends the conversation with the tools' schemas,
runs every tool call the reply asks for (``message.tool_calls``, never ``finish_reason``: some
providers report ``"stop"`` on tool calls), appends each result as a ``tool`` message and asks
again, until the model answers without a call or a limit is reached:

- ``max_tool_calls``: calls past it are not run (their result is a ``limit`` error) and the next
  request hides the tools (``tool_choice="none"``), so the model gives its answer;
- ``max_rounds``: model requests in all;
- ``max_tokens``: completion tokens over the whole conversation (each request may use what is left).

Tool failures (malformed JSON, an unknown tool, a schema violation, bad PDDL) go back to the
model as the tool's result; nothing a model writes raises out of the loop.  A model call that
fails raises when nothing has been answered yet, else ends the loop (``stopped="model-error"``)
with the answer so far.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from typing import Any

from sct_sdk.errors import SctError
from sct_sdk.replies import field as get
from sct_sdk.tools import Tool, ToolError, ToolResult, unknown_tool

#: why a loop ended
STOPS = ("answer", "max-tool-calls", "max-rounds", "token-budget", "model-error")


@dataclass(frozen=True)
class AgentLimits:
    """Bounds on one conversation (see the module docstring)."""

    max_tool_calls: int = 4
    max_rounds: int = 8
    max_tokens: int = 16384

    def __post_init__(self) -> None:
        for name, least in (("max_tool_calls", 0), ("max_rounds", 1), ("max_tokens", 1)):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < least:
                raise SctError(f"--{name.replace('_', '-')} must be an integer of at least {least}, not {value!r}")

    def to_json(self) -> dict[str, int]:
        return {"max_tool_calls": self.max_tool_calls, "max_rounds": self.max_rounds, "max_tokens": self.max_tokens}


@dataclass(frozen=True)
class ToolCallRecord:
    """One tool call a model made: what it asked and what it got."""

    round: int
    name: str
    arguments: str  # as the model wrote them
    ok: bool
    result: Any = None
    error: dict[str, Any] | None = None  # the ``ToolError`` JSON when not ``ok``
    latency_s: float = 0.0

    def to_json(self) -> dict[str, Any]:
        return {"round": self.round, "name": self.name, "arguments": self.arguments, "ok": self.ok,
                "result": self.result, "error": self.error, "latency_s": round(self.latency_s, 4)}


@dataclass
class AgentRun:
    """A finished conversation."""

    content: str  # the last non-empty answer text ("" when the model wrote none)
    messages: list[dict[str, Any]]  # the whole conversation, tool results included
    tool_calls: list[ToolCallRecord] = field(default_factory=list)
    rounds: int = 0
    completion_tokens: int | None = None
    prompt_tokens: int | None = None
    finish_reason: str | None = None
    stopped: str = "answer"  # one of ``STOPS``
    error: str | None = None  # the failed model call, when ``stopped == "model-error"``


def run_agent(model: Any, messages: list[dict[str, Any]], tools: list[Tool], limits: AgentLimits = AgentLimits(),
              **options: Any) -> AgentRun:
    """Run the loop on ``model`` (anything with ``chat(messages, **options)`` returning an OpenAI-style
    completion); ``options`` go to every request (``temperature``, ...)."""
    by_name = {tool.name: tool for tool in tools}
    schemas = [tool.openai_schema() for tool in tools]
    run = AgentRun(content="", messages=[dict(m) for m in messages])
    calls_left = limits.max_tool_calls
    used = 0
    while True:
        if run.rounds == limits.max_rounds:
            run.stopped = "max-rounds"
            return run
        if used >= limits.max_tokens:
            run.stopped = "token-budget"
            return run
        request = {**options, "max_tokens": limits.max_tokens - used}
        if schemas:
            request["tools"] = schemas
            if calls_left == 0:
                request["tool_choice"] = "none"
        run.rounds += 1
        try:
            response = model.chat(run.messages, **request)
            message, finish, tokens = _read(response)
        except Exception as exc:  # noqa: BLE001 (a failed call ends the conversation, scored as it stands)
            if run.rounds == 1:
                raise
            run.stopped, run.error = "model-error", f"{type(exc).__name__}: {exc}".splitlines()[0]
            return run
        completion, prompt = tokens
        used += completion or 0
        run.completion_tokens = _add(run.completion_tokens, completion)
        run.prompt_tokens = _add(run.prompt_tokens, prompt)
        run.finish_reason = finish
        content = get(message, "content")
        content = content if isinstance(content, str) else ""
        if content.strip():
            run.content = content
        requested = _tool_calls(message)
        assistant: dict[str, Any] = {"role": "assistant", "content": content or None}
        if not requested:
            run.messages.append(assistant)
            return run
        if calls_left == 0:  # the tools were hidden and the model still calls them
            run.messages.append(assistant)
            run.stopped = "max-tool-calls"
            return run
        run.messages.append({**assistant, "tool_calls": requested})
        for call in requested:
            name, arguments = call["function"]["name"], call["function"]["arguments"]
            started = time.perf_counter()
            if calls_left == 0:
                result = _limit_reached(limits.max_tool_calls)
            else:
                calls_left -= 1
                tool = by_name.get(name)
                result = unknown_tool(name, by_name) if tool is None else tool.invoke(arguments)
            run.tool_calls.append(ToolCallRecord(
                run.rounds, name, arguments, result.ok, result.value if result.ok else None,
                None if result.ok else result.error.to_json()["error"],  # type: ignore[union-attr]
                time.perf_counter() - started))
            run.messages.append({"role": "tool", "tool_call_id": call["id"], "name": name, "content": result.text()})


def _read(response: Any) -> tuple[Any, str | None, tuple[int | None, int | None]]:
    """The message, finish reason and (completion, prompt) token counts of a chat completion."""
    choices = get(response, "choices")
    if not choices:
        raise SctError(f"malformed response (no choices): {str(response)[:200]!r}")
    usage = get(response, "usage")
    return get(choices[0], "message"), get(choices[0], "finish_reason"), (
        _count(get(usage, "completion_tokens")), _count(get(usage, "prompt_tokens")))


def _tool_calls(message: Any) -> list[dict[str, Any]]:
    """The message's tool calls as plain OpenAI dicts (ids filled in where a provider leaves them out)."""
    calls = []
    for index, call in enumerate(get(message, "tool_calls") or []):
        function = get(call, "function")
        arguments = get(function, "arguments")
        calls.append({
            "id": get(call, "id") or f"call_{index}",
            "type": "function",
            "function": {"name": str(get(function, "name") or ""),
                         "arguments": arguments if isinstance(arguments, str) else _dump(arguments)},
        })
    return calls


def _dump(value: Any) -> str:
    return json.dumps(value if value is not None else {})


def _limit_reached(limit: int) -> ToolResult:
    return ToolResult(ok=False, error=ToolError("limit", f"the limit of {limit} tool calls is reached: give your final answer"))


def _count(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 0 else None


def _add(total: int | None, value: int | None) -> int | None:
    return total if value is None else (total or 0) + value

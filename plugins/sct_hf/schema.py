"""The options of an OpenAI chat-completion request, checked against a schema (pydantic, strict:
``true`` is not a number, ``"5"`` not an integer), so a bad value is a ``ChatRequestError``
naming its field rather than a failure deep in generation."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator
from typing_extensions import TypedDict

from .messages import ChatRequestError

#: OpenAI's bounds: choices per request, stop sequences, top log-probabilities
MAX_N, MAX_STOP, MAX_TOP_LOGPROBS = 128, 4, 20

Positive = Annotated[int, Field(ge=1)]


class _Function(TypedDict, total=False):
    name: Annotated[str, Field(min_length=1)]
    description: str | None
    parameters: dict[str, Any]


class _Tool(TypedDict):
    type: Literal["function"]
    function: _Function


class _StreamOptions(TypedDict, total=False):
    include_usage: bool


class _ResponseFormat(TypedDict, total=False):
    type: str


class ChatOptions(BaseModel):
    """Every option of a chat request this server reads; others are accepted and ignored."""

    model_config = ConfigDict(strict=True, extra="allow")

    max_tokens: Positive | None = None
    max_completion_tokens: Positive | None = None
    n: Annotated[int, Field(ge=1, le=MAX_N)] | None = None
    temperature: Annotated[float, Field(ge=0, le=2)] | None = None
    top_p: Annotated[float, Field(gt=0, le=1)] | None = None
    stop: Any = None
    seed: Annotated[int, Field(ge=-(2**63), lt=2**63)] | None = None
    tools: list[_Tool] | None = None
    tool_choice: Any = None
    stream: bool | None = None
    stream_options: _StreamOptions | None = None
    logprobs: bool | None = None
    top_logprobs: Annotated[int, Field(ge=0, le=MAX_TOP_LOGPROBS)] | None = None
    response_format: _ResponseFormat | None = None

    @field_validator("stop", mode="before")
    @classmethod
    def _stop(cls, value: Any) -> Any:
        if value is None:
            return value
        stops = [value] if isinstance(value, str) else value
        if not (isinstance(stops, list) and len(stops) <= MAX_STOP and all(isinstance(s, str) and s for s in stops)):
            raise ValueError(f"must be a string or a list of at most {MAX_STOP} strings, none of them empty")
        return value

    @field_validator("tool_choice", mode="before")
    @classmethod
    def _tool_choice(cls, value: Any) -> Any:
        if value is None or value in ("none", "auto", "required"):
            return value
        function = value.get("function") if isinstance(value, dict) else None
        if isinstance(function, dict) and value.get("type") == "function" and isinstance(function.get("name"), str):
            return value
        raise ValueError('must be "none", "auto", "required" or {"type": "function", "function": {"name": ...}}')


def check_options(options: dict[str, Any]) -> ChatOptions:
    """``options`` checked, or a ``ChatRequestError`` naming the first bad field (its ``param``)."""
    try:
        checked = ChatOptions.model_validate(options)
    except ValidationError as exc:
        error = exc.errors()[0]
        param = "".join(f"[{part}]" if isinstance(part, int) else f".{part}" for part in error["loc"]).lstrip(".")
        message = error["msg"]
        reason = str(error["ctx"]["error"]) if error["type"] == "value_error" else message[0].lower() + message[1:]
        raise ChatRequestError(f"{param}: {reason}, got {error['input']!r:.80}", param=param) from None
    _check_combinations(checked)
    return checked


def _check_combinations(options: ChatOptions) -> None:
    """What the schema alone cannot say: options that need others, and what is refused."""
    if options.top_logprobs is not None and not options.logprobs:
        raise ChatRequestError("top_logprobs: needs logprobs=true", param="top_logprobs")
    if options.response_format is not None and options.response_format.get("type", "text") != "text":
        raise ChatRequestError(f"response_format: only {{'type': 'text'}} is supported; this server does not "
                               f"constrain replies to JSON, got {options.response_format!r}", param="response_format")
    choice = options.tool_choice
    if choice == "required" or isinstance(choice, dict):
        if not options.tools:
            raise ChatRequestError(f"tool_choice: {choice!r} needs tools", param="tool_choice")
        if isinstance(choice, dict):
            name = choice["function"]["name"]
            names = [tool["function"].get("name") for tool in options.tools]
            if name not in names:
                raise ChatRequestError(f"tool_choice: no tool is named {name!r}; the tools are "
                                       f"{', '.join(map(str, names))}", param="tool_choice")

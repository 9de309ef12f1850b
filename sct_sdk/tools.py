"""One ``Tool`` type for agents: an OpenAI/litellm tool schema, an MCP tool, and a callable."""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Callable


@dataclass(frozen=True)
class Tool:
    """A function a language model may call.

    ``parameters`` is a JSON Schema object describing the keyword arguments of ``function``;
    ``function`` returns something JSON-serialisable.
    """

    name: str
    description: str
    parameters: dict[str, Any]
    function: Callable[..., Any]

    def __call__(self, **kwargs: Any) -> Any:
        return self.function(**kwargs)

    def openai_schema(self) -> dict[str, Any]:
        """The tool in the OpenAI chat-completions ``tools`` format (what litellm takes)."""
        return {
            "type": "function",
            "function": {"name": self.name, "description": self.description, "parameters": self.parameters},
        }

    def mcp_schema(self) -> dict[str, Any]:
        """The tool as a Model Context Protocol ``tools/list`` entry."""
        return {"name": self.name, "description": self.description, "inputSchema": self.parameters}

    def call_json(self, arguments: str | dict[str, Any]) -> str:
        """Run the tool on a model's JSON arguments and return the JSON result."""
        kwargs = json.loads(arguments) if isinstance(arguments, str) else arguments
        return json.dumps(self(**kwargs))

"""One ``Tool`` type for agents: an OpenAI/litellm tool schema, an MCP tool, and a callable.

``Tool.from_function`` reads the JSON schema off type hints and a Google-style docstring (as
transformers' ``get_json_schema`` does); ``Tool.invoke`` runs a model's tool call and never
raises: bad arguments and failures come back as a ``ToolResult`` holding a ``ToolError``.
"""

from __future__ import annotations

import inspect
import json
import re
import types
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, Union, get_args, get_origin, get_type_hints

from .errors import PDDLError, PlanFormatError, SctError, UnknownComponentError

_SCALARS: dict[Any, str] = {str: "string", int: "integer", float: "number", bool: "boolean", type(None): "null"}
_PY_SCALARS = {name: hint for hint, name in _SCALARS.items()}
_SECTION = re.compile(r"^(Args|Arguments|Returns|Raises|Yields|Examples?):\s*$", re.MULTILINE)
_ARG = re.compile(r"^(\w+)(?:\s*\([^()\n]*\))?:\s*(.*)$")


@dataclass(frozen=True)
class ToolError:
    """Why a tool call failed: a ``kind`` a program can branch on and a message for the model."""

    #: "bad-arguments" | "unknown-tool" | "pddl" | "plan-format" | "unknown-component" | "perception" |
    #: "skill" | "internal";
    #: "limit" from an agent loop whose tool-call budget is spent (``sct_tools.agent``)
    kind: str
    message: str
    where: str | None = None  # "domain.pddl:3:7" for PDDL, the argument path for a schema failure

    def to_json(self) -> dict[str, Any]:
        return {"error": {"kind": self.kind, "message": self.message, "where": self.where}}


@dataclass(frozen=True)
class ToolResult:
    """The outcome of ``Tool.invoke``: a JSON value, or an error."""

    ok: bool
    value: Any = None
    error: ToolError | None = None

    def to_json(self) -> Any:
        return self.value if self.ok else self.error.to_json()  # type: ignore[union-attr]

    def text(self) -> str:
        """The result as the JSON text a tool message carries."""
        return json.dumps(self.to_json())


def unknown_tool(name: str, known: Iterable[str]) -> ToolResult:
    """The result of calling a tool that does not exist; the message lists the known ones."""
    names = ", ".join(sorted(known)) or "none"
    return _failure("unknown-tool", f"no tool named '{name}' (known tools: {names})")


def _failure(kind: str, message: str, where: str | None = None) -> ToolResult:
    return ToolResult(ok=False, error=ToolError(kind, message, where))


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

    @classmethod
    def from_function(cls, fn: Callable[..., Any], name: str | None = None, description: str | None = None) -> Tool:
        """A tool whose schema comes from ``fn``'s type hints and Google-style docstring.

        Every parameter needs a type hint and an ``Args:`` entry; one with a default is optional.
        """
        summary, arg_docs = _parse_docstring(inspect.getdoc(fn) or "")
        hints = get_type_hints(fn)
        properties: dict[str, Any] = {}
        required: list[str] = []
        for param in inspect.signature(fn).parameters.values():
            if param.name not in hints:
                raise TypeError(f"tool {fn.__name__}: parameter '{param.name}' has no type hint")
            if param.name not in arg_docs:
                raise TypeError(f"tool {fn.__name__}: parameter '{param.name}' has no description under 'Args:'")
            properties[param.name] = {**_schema_of(hints[param.name]), "description": arg_docs[param.name]}
            if param.default is inspect.Parameter.empty:
                required.append(param.name)
        parameters: dict[str, Any] = {"type": "object", "properties": properties}
        if required:
            parameters["required"] = required
        text = description if description is not None else summary
        if not text:
            raise TypeError(f"tool {fn.__name__}: no description (give a docstring or description=...)")
        return cls(name or fn.__name__, text, parameters, fn)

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

    def as_function(self) -> Callable[..., Any]:
        """A plain keyword-only function with this tool's name, signature, hints and a Google-style
        docstring, for frameworks that read tools off functions (transformers, smolagents, ...)."""
        properties = self.parameters.get("properties", {})
        required = list(self.parameters.get("required", []))
        defaults = _defaults(self.function)
        params = [
            inspect.Parameter(
                name, inspect.Parameter.KEYWORD_ONLY, annotation=_hint_of(properties[name]),
                default=inspect.Parameter.empty if name in required else defaults.get(name),
            )
            for name in required + [n for n in properties if n not in required]
        ]

        def function(**kwargs: Any) -> Any:
            return self.function(**kwargs)

        function.__name__ = function.__qualname__ = self.name
        function.__signature__ = inspect.Signature(params)  # type: ignore[attr-defined]
        function.__annotations__ = {p.name: p.annotation for p in params}
        args = "".join(f"\n    {n}: {properties[n].get('description', '')}" for n in properties)
        function.__doc__ = self.description + (f"\n\nArgs:{args}" if args else "")
        return function

    def invoke(self, arguments: str | dict[str, Any] | None) -> ToolResult:
        """Run a model's tool call: arguments checked against the schema, errors as values."""
        try:
            kwargs = json.loads(arguments) if isinstance(arguments, str) else ({} if arguments is None else arguments)
        except json.JSONDecodeError as exc:
            return _failure("bad-arguments", f"the arguments are not JSON: {exc}")
        if not isinstance(kwargs, dict):
            return _failure("bad-arguments", f"the arguments must be a JSON object, not {type(kwargs).__name__}")
        problem = self._check(kwargs)
        if problem is not None:
            return problem
        try:
            value = self.function(**kwargs)
            json.dumps(value)
        except PDDLError as exc:
            return _failure("pddl", exc.message, f"{exc.filename}:{exc.line}:{exc.col}")
        except PlanFormatError as exc:
            return _failure("plan-format", str(exc))
        except UnknownComponentError as exc:
            return _failure("unknown-component", str(exc))
        except SctError as exc:
            return _failure(exc.tool_kind, str(exc))
        except Exception as exc:  # noqa: BLE001 (a tool call must never take the agent loop down)
            return _failure("internal", f"{type(exc).__name__}: {exc}")
        return ToolResult(ok=True, value=value)

    def _check(self, kwargs: dict[str, Any]) -> ToolResult | None:
        """A bad-arguments result for the first schema violation (unknown names included), else None."""
        import jsonschema

        error = jsonschema.exceptions.best_match(jsonschema.Draft202012Validator(_strict(self.parameters)).iter_errors(kwargs))
        return None if error is None else _failure("bad-arguments", error.message, error.json_path)


def _strict(schema: dict[str, Any]) -> dict[str, Any]:
    """The schema as ``invoke`` checks it: no undeclared arguments, ``nullable`` admitting null."""

    def visit(node: Any) -> Any:
        if isinstance(node, list):
            return [visit(n) for n in node]
        if not isinstance(node, dict):
            return node
        out = {k: visit(v) for k, v in node.items() if k != "nullable"}
        return {"anyOf": [out, {"type": "null"}]} if node.get("nullable") else out

    return {"additionalProperties": False, **visit(schema)}


def _parse_docstring(doc: str) -> tuple[str, dict[str, str]]:
    """A Google-style docstring -> (the text before the first section, ``Args:`` name -> description)."""
    sections = list(_SECTION.finditer(doc))
    summary = doc[: sections[0].start()].strip() if sections else doc.strip()
    args: dict[str, str] = {}
    for i, section in enumerate(sections):
        if section.group(1) not in ("Args", "Arguments"):
            continue
        end = sections[i + 1].start() if i + 1 < len(sections) else len(doc)
        lines = [line for line in doc[section.end(): end].splitlines() if line.strip()]
        indent = min((len(line) - len(line.lstrip()) for line in lines), default=0)
        current = None
        for line in lines:
            match = _ARG.match(line[indent:]) if len(line) - len(line.lstrip()) == indent else None
            if match:
                current = match.group(1)
                args[current] = match.group(2).strip()
            elif current is not None:
                args[current] = f"{args[current]} {line.strip()}".strip()
    return summary, args


def _schema_of(hint: Any) -> dict[str, Any]:
    """A type hint -> its JSON schema, spelt as transformers' ``get_json_schema`` spells it."""
    origin, args = get_origin(hint), get_args(hint)
    if hint in _SCALARS:
        return {"type": _SCALARS[hint]}
    if hint is Any:
        return {}
    if hint in (list, dict):
        return {"type": "array" if hint is list else "object"}
    if origin is list:
        return {"type": "array", "items": _schema_of(args[0])} if args else {"type": "array"}
    if origin is dict:
        return {"type": "object", "additionalProperties": _schema_of(args[1])} if len(args) == 2 else {"type": "object"}
    if origin in (Union, types.UnionType):
        subtypes = [_schema_of(a) for a in args if a is not type(None)]
        if len(subtypes) == 1:
            out = subtypes[0]
        elif all(s.keys() == {"type"} and isinstance(s["type"], str) for s in subtypes):
            names = sorted({s["type"] for s in subtypes})
            out = {"type": names[0] if len(names) == 1 else names}
        else:
            out = {"anyOf": subtypes}
        if type(None) in args:
            out["nullable"] = True
        return out
    raise TypeError(f"no JSON schema for the type hint {hint!r} (use str, int, float, bool, list, dict, Optional)")


def _hint_of(schema: dict[str, Any]) -> Any:
    """A JSON schema (as ``_schema_of`` writes them) -> a type hint with that schema."""
    if "anyOf" in schema:
        options = [_hint_of(s) for s in schema["anyOf"]]
    elif isinstance(schema.get("type"), list):
        options = [_hint_of({"type": t}) for t in schema["type"]]
    else:
        kind = schema.get("type")
        if kind == "array":
            options = [list[_hint_of(schema["items"])] if "items" in schema else list]
        elif kind == "object":
            extra = schema.get("additionalProperties")
            options = [dict[str, _hint_of(extra)] if isinstance(extra, dict) else dict]
        elif kind is None:
            options = [Any]
        else:
            options = [_PY_SCALARS[kind]]
    if schema.get("nullable"):
        options.append(type(None))
    return Union[tuple(options)] if len(options) > 1 else options[0]  # noqa: UP007 (built at run time)


def _defaults(fn: Callable[..., Any]) -> dict[str, Any]:
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):  # builtins without a signature
        return {}
    return {p.name: p.default for p in params if p.default is not inspect.Parameter.empty}

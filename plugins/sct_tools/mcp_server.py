"""The tools registry as a Model Context Protocol server, over stdio or streamable HTTP.

Needs the ``mcp`` extra; ``sct mcp`` names it when the import fails.
"""

from __future__ import annotations

import socket
from importlib.metadata import PackageNotFoundError, version
from typing import Any, Callable

import anyio
import mcp_types as types
from mcp.server.context import ServerRequestContext
from mcp.server.lowlevel import Server
from mcp.server.stdio import stdio_server

from sct_sdk.errors import SctError
from sct_sdk.host import Sct
from sct_sdk.tools import ToolResult, unknown_tool

#: Where the streamable-HTTP endpoint lives on the server.
HTTP_PATH = "/mcp"


def _version() -> str:
    try:
        return version("sct")
    except PackageNotFoundError:
        return ""


def call(sct: Sct, name: str, arguments: dict[str, Any] | None) -> ToolResult:
    """Run the tool ``name`` on ``arguments``; an unknown name is an ``unknown-tool`` result."""
    tools = sct.tools
    if name not in tools:
        return unknown_tool(name, tools.names())
    return tools.get(name).invoke(arguments)


def build_server(sct: Sct) -> Server[Any]:
    """An MCP server listing ``sct.tools`` in registry order and calling them on request."""

    async def list_tools(ctx: ServerRequestContext[Any],
                         params: types.PaginatedRequestParams | None) -> types.ListToolsResult:
        return types.ListToolsResult(tools=[types.Tool.model_validate(t.mcp_schema()) for t in sct.tools])

    async def call_tool(ctx: ServerRequestContext[Any], params: types.CallToolRequestParams) -> types.CallToolResult:
        # tools are synchronous and may plan for seconds: keep the event loop free meanwhile
        result = await anyio.to_thread.run_sync(call, sct, params.name, params.arguments)
        return types.CallToolResult(content=[types.TextContent(type="text", text=result.text())],
                                    is_error=not result.ok)

    return Server("sct", version=_version(), on_list_tools=list_tools, on_call_tool=call_tool)


def serve_stdio(sct: Sct) -> None:
    """Serve ``sct.tools`` over this process's stdin/stdout until stdin closes."""
    server = build_server(sct)

    async def main() -> None:
        async with stdio_server() as (read_stream, write_stream):
            await server.run(read_stream, write_stream, server.create_initialization_options())

    anyio.run(main)


def serve_http(sct: Sct, host: str = "127.0.0.1", port: int = 8000,
               on_ready: Callable[[str], None] | None = None) -> None:
    """Serve ``sct.tools`` over streamable HTTP at ``http://HOST:PORT/mcp`` (port 0: a free one).

    ``on_ready`` receives the endpoint URL once the socket listens.
    """
    import uvicorn

    app = build_server(sct).streamable_http_app(streamable_http_path=HTTP_PATH, host=host)
    sock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as exc:
        sock.close()
        raise SctError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None
    sock.listen(128)
    bound = sock.getsockname()[1]
    server = uvicorn.Server(uvicorn.Config(app, log_level="warning", access_log=False))
    if on_ready is not None:
        shown = f"[{host}]" if ":" in host else host
        on_ready(f"http://{shown}:{bound}{HTTP_PATH}")
    server.run(sockets=[sock])

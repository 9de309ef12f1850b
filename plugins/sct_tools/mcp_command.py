"""``sct mcp``: sct's tools served to Model Context Protocol clients."""

from __future__ import annotations

import click

from sct_sdk.errors import SctError

#: The line a user without the ``mcp`` extra sees.
MISSING_EXTRA = "`sct mcp` needs the MCP library: pip install 'sct[mcp]'"


@click.command("mcp")
@click.option("--port", type=click.IntRange(0, 65535), default=None,
              help="Serve streamable HTTP on this TCP port (0: any free port) instead of stdio.")
@click.option("--host", default="127.0.0.1", show_default=True, help="Address to listen on with --port.")
def mcp_command(port: int | None, host: str) -> None:
    """Serve sct's tools (solve_pddl, validate_plan, ...) over MCP.

    Over stdio by default (stdout carries JSON-RPC only; logs go to stderr). With --port,
    over streamable HTTP at http://HOST:PORT/mcp.
    """
    try:
        from . import mcp_server
    except ImportError as exc:
        if (exc.name or "").split(".")[0] not in ("mcp", "mcp_types"):
            raise
        raise SctError(MISSING_EXTRA) from None
    from sct_sdk import default_sct

    sct = default_sct()
    if port is None:
        mcp_server.serve_stdio(sct)
    else:
        mcp_server.serve_http(sct, host=host, port=port,
                              on_ready=lambda url: click.echo(f"serving at {url}", err=True))

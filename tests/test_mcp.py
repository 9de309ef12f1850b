"""``sct mcp``: the tools registry served over MCP, checked through the MCP client library."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import threading
from contextlib import asynccontextmanager, contextmanager
from pathlib import Path
from typing import Any, AsyncIterator, Callable, Iterator

import pytest

pytest.importorskip("mcp")

from anyio.from_thread import BlockingPortal, start_blocking_portal
from mcp import ClientSession
from mcp.client.stdio import StdioServerParameters, stdio_client
from mcp.client.streamable_http import streamable_http_client

from sct_sdk import Sct
from sct_sdk.plugins import create_plugin_manager

SCT = str(Path(sys.executable).with_name("sct"))
LIMITED = "pddl,validator,tools"


def _env(**extra: str) -> dict[str, str]:
    return {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HUB_DISABLE_TELEMETRY": "1",
            "LITELLM_LOCAL_MODEL_COST_MAP": "True", "OMP_NUM_THREADS": "1", **extra}


class McpClient:
    """A connected ``ClientSession`` driven from synchronous test code."""

    def __init__(self, portal: BlockingPortal, session: ClientSession):
        self.portal = portal
        self.session = session

    def schemas(self) -> list[dict[str, Any]]:
        tools = self.portal.call(self.session.list_tools).tools
        return [{"name": t.name, "description": t.description, "inputSchema": t.input_schema} for t in tools]

    def call(self, name: str, arguments: dict[str, Any] | None) -> tuple[bool, Any]:
        """``(is_error, payload)`` of one ``tools/call``; the payload is the one text item, parsed."""
        result = self.portal.call(self.session.call_tool, name, arguments)
        assert len(result.content) == 1 and result.content[0].type == "text"
        return bool(result.is_error), json.loads(result.content[0].text)


@contextmanager
def _connect(open_transport: Callable[[], Any]) -> Iterator[McpClient]:
    @asynccontextmanager
    async def session() -> AsyncIterator[ClientSession]:
        async with open_transport() as (read, write), ClientSession(read, write) as client:
            await client.initialize()
            yield client

    with start_blocking_portal() as portal, portal.wrap_async_context_manager(session()) as client:
        yield McpClient(portal, client)


def _stdio(env: dict[str, str]) -> Callable[[], Any]:
    return lambda: stdio_client(StdioServerParameters(command=SCT, args=["mcp"], env=env))


@contextmanager
def _http_server(env: dict[str, str]) -> Iterator[str]:
    """``sct mcp --port 0`` in a child process; yields the URL it prints on stderr."""
    proc = subprocess.Popen([SCT, "mcp", "--port", "0"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    assert proc.stderr is not None
    try:
        seen = []
        for line in proc.stderr:
            seen.append(line)
            if line.startswith("serving at "):
                break
        else:
            raise AssertionError(f"sct mcp --port 0 exited {proc.wait()} without serving: {''.join(seen)}")
        threading.Thread(target=proc.stderr.read, daemon=True).start()  # never let a full pipe stall it
        yield line.split()[-1]
    finally:
        proc.terminate()
        proc.wait(timeout=30)


@pytest.fixture(scope="module", params=["stdio", "http"])
def client(request) -> Iterator[McpClient]:
    if request.param == "stdio":
        with _connect(_stdio(_env())) as connected:
            yield connected
    else:
        with _http_server(_env()) as url, _connect(lambda: streamable_http_client(url)) as connected:
            yield connected


@pytest.fixture(scope="module")
def blocks(ipc_corpus) -> dict[str, str]:
    folder = ipc_corpus / "blocks"
    return {"domain": (folder / "domain.pddl").read_text(), "problem": (folder / "probBLOCKS-4-1.pddl").read_text()}


def test_lists_the_registry_in_order(client, sct):
    assert client.schemas() == [t.mcp_schema() for t in sct.tools]


def test_solves_and_validates_blocksworld(client, sct, blocks):
    is_error, solved = client.call("solve_pddl", blocks)
    assert not is_error
    assert solved == sct.tools.get("solve_pddl").invoke(blocks).to_json()
    plan = solved["plan"]
    assert solved["status"] == "solved" and plan

    is_error, checked = client.call("validate_plan", {**blocks, "plan": "\n".join(plan)})
    assert not is_error and checked["success"] is True

    is_error, checked = client.call("validate_plan", {**blocks, "plan": "\n".join(plan[:-1])})
    assert not is_error and checked["success"] is False


@pytest.mark.parametrize("name, arguments, kind", [
    ("no_such_tool", {}, "unknown-tool"),
    ("solve_pddl", None, "bad-arguments"),
    ("solve_pddl", {"domain": "(define"}, "bad-arguments"),
    ("validate_plan", {"domain": 5, "problem": [], "plan": {}}, "bad-arguments"),
    ("solve_pddl", {"domain": "(define (domain d))", "problem": "(define", "colour": "red"}, "bad-arguments"),
    ("solve_pddl", {"domain": "(define", "problem": "(define"}, "pddl"),
])
def test_bad_call_is_an_error_and_the_next_call_works(client, sct, blocks, name, arguments, kind):
    is_error, payload = client.call(name, arguments)
    assert is_error and payload["error"]["kind"] == kind and payload["error"]["message"]
    if kind == "unknown-tool":
        assert all(known in payload["error"]["message"] for known in sct.tools.names())

    is_error, solved = client.call("solve_pddl", blocks)
    assert not is_error and solved["plan"]


def test_load_plugins_limits_what_the_server_has(blocks):
    """Without the search plugin the tools are still listed, but solving has no planner."""
    env = _env(SCT_LOAD_PLUGINS=LIMITED)
    expected = Sct(create_plugin_manager(env={"SCT_LOAD_PLUGINS": LIMITED})).tools
    with _connect(_stdio(env)) as limited:
        assert limited.schemas() == [t.mcp_schema() for t in expected]
        assert {"solve_pddl", "validate_plan"} <= set(expected.names())
        is_error, payload = limited.call("solve_pddl", blocks)
        assert is_error and payload["error"]["kind"] == "unknown-component"
        assert "planner" in payload["error"]["message"]
        is_error, checked = limited.call("validate_plan", {**blocks, "plan": "(pick-up b)"})
        assert not is_error and checked["first_failure"]["kind"] == "unsatisfied-precondition"


def test_stdout_carries_json_rpc_only_and_bad_messages_are_answered():
    """Raw JSON-RPC: garbage and ill-typed params get errors, and the server goes on answering."""
    hello = {"protocolVersion": "2025-06-18", "capabilities": {}, "clientInfo": {"name": "test", "version": "0"}}
    messages = [
        {"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": hello},
        {"jsonrpc": "2.0", "method": "notifications/initialized"},
        {"jsonrpc": "2.0", "id": 2, "method": "tools/call", "params": {"name": "solve_pddl", "arguments": "x"}},
        {"jsonrpc": "2.0", "id": 3, "method": "tools/call", "params": {"name": "nope"}},
    ]
    proc = subprocess.Popen([SCT, "mcp"], env=_env(), stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            stderr=subprocess.DEVNULL, text=True)
    assert proc.stdin is not None and proc.stdout is not None
    guard = threading.Timer(60, proc.kill)
    guard.start()
    try:
        proc.stdin.write("this is not JSON\n" + "".join(json.dumps(m) + "\n" for m in messages))
        proc.stdin.flush()
        replies: dict[int, dict[str, Any]] = {}
        while 3 not in replies:
            line = proc.stdout.readline()
            assert line, f"the server stopped before answering everything: {replies}"
            reply = json.loads(line)
            assert reply["jsonrpc"] == "2.0"
            replies[reply["id"]] = reply
        proc.stdin.close()
        assert proc.wait(timeout=30) == 0
        assert proc.stdout.read() == ""
    finally:
        guard.cancel()
        proc.kill()
    assert replies[1]["result"]["serverInfo"]["name"] == "sct"
    assert "error" in replies[2]
    assert replies[3]["result"]["isError"] is True
    assert json.loads(replies[3]["result"]["content"][0]["text"])["error"]["kind"] == "unknown-tool"


@pytest.mark.parametrize("args", [["mcp"], ["mcp", "--port", "0"]])
def test_without_the_extra_one_line_names_it(args):
    blocked = "import sys; sys.modules['mcp'] = None; from sct_cli.main import main; sys.argv[0] = 'sct'; main()"
    done = subprocess.run([sys.executable, "-c", blocked, *args], env=_env(), capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 2
    assert done.stdout == ""
    assert done.stderr.splitlines() == ["error: `sct mcp` needs the MCP library: pip install 'sct[mcp]'"]


def test_a_port_in_use_is_one_clear_line():
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        done = subprocess.run([SCT, "mcp", "--port", str(port)], env=_env(), capture_output=True, text=True,
                              timeout=60)
    assert done.returncode == 2
    assert done.stderr.startswith(f"error: cannot listen on 127.0.0.1:{port}: ") and "Traceback" not in done.stderr

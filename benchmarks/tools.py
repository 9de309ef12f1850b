"""Agent-tool overhead: ``Tool.invoke`` against a direct call, and MCP ``tools/call`` round trips.

    python benchmarks/tools.py [--calls 200]

The call is ``validate_plan`` on the 40-step plan of ``validation.py`` (a random 14-block
Blocksworld problem, Fast Downward's lama-first plan), as an agent makes it: the PDDL texts and
the plan as arguments.  Rows: the tool's function called directly (parse + validate: the
floor), ``Tool.invoke`` on a dict and on the JSON text a model writes (schema check and error
capture added), the task-bound ``check_plan`` of the critique loop (the task parsed once:
plan reading and validation only), directly and through ``invoke``, and
``tools/call`` through the MCP client library against ``sct mcp`` over stdio and over
streamable HTTP (``--port 0``), each median and p95 over ``--calls`` calls after 5 warm-ups.
Ratios are against the direct call.  Needs the ``peers`` extra (Fast Downward) and ``mcp``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from harness import call_timings, fmt_s, print_table
from validation import forty_step_problem

WARMUP = 5


async def mcp_timings(open_transport, arguments: dict, calls: int) -> list[float]:
    from mcp import ClientSession

    async with open_transport() as streams, ClientSession(streams[0], streams[1]) as session:
        await session.initialize()
        out = []
        for i in range(WARMUP + calls):
            start = time.perf_counter()
            result = await session.call_tool("validate_plan", arguments)
            elapsed = time.perf_counter() - start
            if result.is_error or not json.loads(result.content[0].text)["success"]:
                raise SystemExit(f"tools/call failed: {result.content[0].text[:200]}")
            if i >= WARMUP:
                out.append(elapsed)
        return out


def http_server(sct: str, env: dict) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen([sct, "mcp", "--port", "0"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)
    for line in proc.stderr:
        if line.startswith("serving at "):
            return proc, line.split()[-1]
    raise SystemExit(f"sct mcp --port 0 exited {proc.wait()} without serving")


def p95(values: list[float]) -> float:
    return statistics.quantiles(values, n=20)[-1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200)
    args = parser.parse_args()

    from mcp.client.stdio import StdioServerParameters, stdio_client
    from mcp.client.streamable_http import streamable_http_client

    from sct_sdk import Sct
    from sct_sdk.agent import PlannerSession

    sct = Sct()
    with tempfile.TemporaryDirectory() as tmp:
        domain_file, problem_file, lines = forty_step_problem(Path(tmp))
        domain, problem = domain_file.read_text(), problem_file.read_text()
    plan = "\n".join(lines)
    arguments = {"domain": domain, "problem": problem, "plan": plan}
    tool = sct.tools.get("validate_plan")
    assert tool.function(**arguments)["success"] and tool.invoke(json.dumps(arguments)).ok
    check = PlannerSession(sct, domain, problem).check_tool()

    measured = {
        "validate_plan, direct function call": call_timings(lambda: tool.function(**arguments), args.calls),
        "validate_plan, Tool.invoke(dict)": call_timings(lambda: tool.invoke(arguments), args.calls),
        "validate_plan, Tool.invoke(JSON text)": call_timings(lambda: tool.invoke(json.dumps(arguments)), args.calls),
        "check_plan (task-bound), direct function call": call_timings(lambda: check.function(plan=plan), args.calls),
        "check_plan (task-bound), Tool.invoke(JSON text)": call_timings(lambda: check.invoke(json.dumps({"plan": plan})),
                                                                   args.calls),
    }
    sct_cli = str(Path(sys.executable).with_name("sct"))
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    measured["validate_plan, MCP tools/call over stdio"] = asyncio.run(mcp_timings(
        lambda: stdio_client(StdioServerParameters(command=sct_cli, args=["mcp"], env=env)), arguments, args.calls))
    proc, url = http_server(sct_cli, env)
    try:
        measured["validate_plan, MCP tools/call over HTTP"] = asyncio.run(mcp_timings(
            lambda: streamable_http_client(url), arguments, args.calls))
    finally:
        proc.terminate()
        proc.wait(timeout=30)

    floor = statistics.median(measured["validate_plan, direct function call"])
    rows = [[name, fmt_s(statistics.median(t)), fmt_s(p95(t)), f"{statistics.median(t) / floor:.2f}x"]
            for name, t in measured.items()]
    print_table(f"validate_plan on a 40-step plan (14 blocks): {args.calls} calls each",
                ["call", "median", "p95", "/ direct"], rows,
                caption="direct: the tool's function (parse domain + problem + plan, validate); ratios: median / direct")


if __name__ == "__main__":
    main()

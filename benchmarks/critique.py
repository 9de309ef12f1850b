"""Tool-critique vs direct for one model: success, first drafts, tool calls, tokens, wall time.

Runs ``sct eval`` on MODEL twice on the same tasks, once with ``--method direct`` and once with
``--method tool-critique`` (greedy), each into its own folder under OUT and timed, then prints
one row per suite and method from the records: success and progress score; for tool-critique
also the success of the *first draft* (the first plan the model sent to ``check_plan``, as the
validator judged it) and how many tasks called the tool; tool calls, completion tokens and wall
time per task; and the ratio of tool-critique to direct.  A killed run resumes (``sct eval``
resumes from its records).

    .venv/bin/python benchmarks/critique.py MODEL --suite HELD_OUT_FOLDER --suite bw-classic \\
        --n 200 --max-tokens 256 --out OUT
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from statistics import mean

from harness import console
from rich.table import Table

METHODS = ("direct", "tool-critique")
SCT = Path(sys.executable).with_name("sct")


def evaluate(model: str, method: str, suites: list[str], args: argparse.Namespace, out: Path) -> float:
    """One ``sct eval`` run; its wall time in seconds."""
    command = [str(SCT), "eval", "--model", model, "--method", method, "--n", str(args.n),
               "--max-tokens", str(args.max_tokens), "--concurrency", "1", "--no-plot", "--out", str(out)]
    for suite in suites:
        command += ["--suite", suite]
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HUB_DISABLE_TELEMETRY": "1", "LITELLM_LOCAL_MODEL_COST_MAP": "True"}
    start = time.perf_counter()
    subprocess.run(command, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def first_draft_success(record: dict) -> bool | None:
    """Whether the first plan sent to ``check_plan`` solved the task (``None``: no call)."""
    for call in record.get("tool_calls") or []:
        if call["name"] == "check_plan":
            return bool(call["ok"] and (call["result"] or {}).get("success"))
    return None


def rows(records: list[dict]) -> dict[str, dict[str, float]]:
    """Per suite: the figures of the table."""
    by_suite: dict[str, list[dict]] = {}
    for record in records:
        by_suite.setdefault(record["suite"], []).append(record)
    figures = {}
    for suite, group in by_suite.items():
        drafts = [first_draft_success(r) for r in group]
        called = [d for d in drafts if d is not None]
        figures[suite] = {
            "n": len(group),
            "success": mean(bool(r["success"]) for r in group),
            "progress": mean(r.get("progress_score") or 0.0 for r in group),
            "first_draft": mean(called) if called else None,
            "called": len(called),
            "calls": mean(len(r.get("tool_calls") or []) for r in group),
            "tokens": mean(r.get("completion_tokens") or 0 for r in group),
        }
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("model")
    parser.add_argument("--suite", action="append", required=True)
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--max-tokens", type=int, default=256)
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args()

    results = {}
    for method in METHODS:
        folder = args.out / method
        wall = evaluate(args.model, method, args.suite, args, folder)
        records = [json.loads(line) for line in (folder / "results.jsonl").read_text().splitlines()]
        results[method] = (wall, len(records), rows(records))

    table = Table(title=f"{args.model}: direct vs tool-critique (greedy, max_tokens {args.max_tokens})")
    for column in ("suite", "method", "n", "success", "progress", "first draft (tasks calling)",
                   "tool calls / task", "tokens / task", "wall s / task"):
        table.add_column(column)
    for suite in results["direct"][2]:
        for method in METHODS:
            wall, total, figures = results[method]
            f = figures[suite]
            draft = "—" if f["first_draft"] is None else f"{f['first_draft']:.3f} ({f['called']})"
            table.add_row(suite, method, str(f["n"]), f"{f['success']:.3f}", f"{f['progress']:.3f}", draft,
                          f"{f['calls']:.2f}", f"{f['tokens']:.0f}", f"{wall / total:.3f}")
    console.print(table)
    (direct_wall, direct_n, direct), (tool_wall, tool_n, tool) = results["direct"], results["tool-critique"]
    for suite in direct:
        a, b = direct[suite], tool[suite]
        console.print(f"{suite}: tool-critique / direct: success {b['success'] - a['success']:+.3f}, "
                      f"tokens x{b['tokens'] / max(a['tokens'], 1):.2f}")
    console.print(f"wall time (whole run incl. load): tool-critique / direct = "
                  f"{(tool_wall / tool_n) / (direct_wall / direct_n):.2f}")


if __name__ == "__main__":
    main()

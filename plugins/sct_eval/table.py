"""Rich tables: the comparison laid out like the paper's Table 1, and failures with token cost.

Both use booktabs-style rules (top, header, bottom; no vertical lines), as the paper's tables
do.  Table 1 has one row per model and the columns *Seen Tasks Success Rate* (BW Classic, BW Hard,
BW Align), *Unseen Tasks Success Rate* (Prepare Experiment, Reorganize Room, Machine Parts
Assembly) and *Overall* (Success Rate, Progress Score).  Suites outside the paper's set come
under *Other*.  As in the paper, the best value of a column is bold and the second best
underlined; each row after the first shows its difference to the first row (``▲.12`` green:
better, ``▼.12`` red: worse, ``=.00`` grey: equal).
"""

from __future__ import annotations

from typing import Any

from rich import box
from rich.markup import escape
from rich.table import Table

from .scoring import FAILURE_CATEGORIES

SEEN = ("bw-classic", "bw-hard", "bw-hard-stack", "bw-hard-unstack", "bw-hard-reorder", "bw-align")
UNSEEN = ("prepare-experiment", "reorganize-room", "machine-parts-assembly")

#: Column headers as the paper prints them.
HEADERS = {
    "bw-classic": "BW\nClassic", "bw-hard": "BW\nHard", "bw-hard-stack": "BW Hard\nStack",
    "bw-hard-unstack": "BW Hard\nUnstack", "bw-hard-reorder": "BW Hard\nReorder", "bw-align": "BW\nAlign",
    "prepare-experiment": "Prepare\nExperiment", "reorganize-room": "Reorganize\nRoom",
    "machine-parts-assembly": "Machine Parts\nAssembly",
}


#: Failure category headers, two short lines each so the table fits 80 columns.
HEADERS_FAILURE = {"no-final": "no\nFINAL", "unparsable": "unpar-\nsable", "invalid-step": "invalid\nstep",
                   "goal-not-reached": "goal\nunmet", "model-error": "model\nerror"}


def column_groups(suites: list[str]) -> list[tuple[str, list[str]]]:
    """``(group title, suites)`` in the paper's order; empty groups left out."""
    seen = [s for s in SEEN if s in suites]
    unseen = [s for s in UNSEEN if s in suites]
    other = [s for s in suites if s not in SEEN and s not in UNSEEN]
    groups = [("Seen", seen), ("Unseen", unseen), ("Other", other)]
    return [(title, members) for title, members in groups if members]


def _ranks(values: list[float | None]) -> list[int | None]:
    """0 for the best value, 1 for the second best distinct value, else ``None``."""
    distinct = sorted({v for v in values if v is not None}, reverse=True)
    return [distinct.index(v) if v is not None and distinct.index(v) < 2 else None for v in values]


def _cell(value: float | None, rank: int | None, reference: float | None, several: bool) -> str:
    if value is None:
        return "–"
    text = f"{value:.2f}"
    if several and rank == 0:
        text = f"[bold]{text}[/bold]"
    elif several and rank == 1:
        text = f"[underline]{text}[/underline]"
    if reference is not None:
        diff = round(value - reference, 2)
        colour, sign = ("green", "▲") if diff > 0 else ("red", "▼") if diff < 0 else ("grey50", "=")
        amount = f"{abs(diff):.2f}".removeprefix("0")  # .12 as the paper prints it
        text += f" [{colour}]{sign}{amount}[/{colour}]"
    return text


def comparison_table(summary: dict[str, Any]) -> Table:
    """Success rate per suite and overall success rate and progress score, one row per run."""
    runs = summary["runs"]
    groups = column_groups(summary["suites"])
    table = Table(title="Planning success rate and progress score", box=box.HORIZONTALS,
                  caption="success rate per suite; best bold, second underlined",
                  caption_justify="left")
    table.add_column("Model", justify="left", overflow="fold", min_width=8)
    columns: list[tuple[str, Any]] = []  # (header, getter)
    for title, members in groups:
        for position, suite in enumerate(members):
            group = title if position == 0 else ""
            columns.append((f"[dim]{group}[/dim]\n{escape(HEADERS.get(suite, suite))}",
                            lambda run, s=suite: run["suites"].get(s, {}).get("success_rate")))
    columns.append(("[dim]Overall[/dim]\nSuccess\nRate", lambda run: run["overall"]["success_rate"]))
    columns.append(("\nProgress\nScore", lambda run: run["overall"]["progress_score"]))
    for header, _ in columns:
        table.add_column(header, justify="right")
    several = len(runs) > 1
    values = [[getter(run) for _, getter in columns] for run in runs]
    ranks = [_ranks([row[c] for row in values]) for c in range(len(columns))]
    for i, run in enumerate(runs):
        cells = [_cell(values[i][c], ranks[c][i], values[0][c] if i > 0 else None, several)
                 for c in range(len(columns))]
        table.add_row(escape(run["label"]), *cells)
    return table


def failure_table(summary: dict[str, Any]) -> Table:
    """Per run: tasks, successes, each failure category, the mean completion tokens and, when a run
    used tools, the mean tool calls per task."""
    table = Table(title="Outcomes and token cost (all suites)", box=box.HORIZONTALS)
    table.add_column("Model", overflow="fold", min_width=10)
    tools = any(run["overall"].get("mean_tool_calls") is not None for run in summary["runs"])
    headers = ("n", "solved", *(HEADERS_FAILURE[c] for c in FAILURE_CATEGORIES), "mean\ntokens")
    for header in headers + (("tool\ncalls",) if tools else ()):
        table.add_column(header, justify="right")
    for run in summary["runs"]:
        s = run["overall"]
        cells = [str(s["n"]), str(s["successes"]), *(str(s["failures"].get(c, 0)) for c in FAILURE_CATEGORIES),
                 _number(s["mean_completion_tokens"], 0)]
        if tools:
            cells.append(_number(s.get("mean_tool_calls"), 2))
        table.add_row(escape(run["label"]), *cells)
    return table


def _number(value: float | None, digits: int) -> str:
    return f"{value:.{digits}f}" if value is not None else "–"

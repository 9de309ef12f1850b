"""``sct conformance``: solve and validate a whole corpus, compared with reference results."""

from __future__ import annotations

import json

from typing import TYPE_CHECKING

import click

if TYPE_CHECKING:  # rich and the corpus runner load when the command runs, not for ``sct --help``
    from rich.table import Table


def _table(summary: dict) -> Table:
    from rich.table import Table

    table = Table(title="corpus conformance")
    for column in ("domain", "problems", "solved", "valid plans", "reference solved"):
        table.add_column(column, justify="left" if column == "domain" else "right")
    for name, d in sorted(summary["domains"].items()):
        table.add_row(name, str(d["problems"]), str(d["solved"]), str(d["valid"]), str(d["reference_solved"]))
    table.add_row("all", str(summary["problems"]), str(summary["solved"]), str(summary["valid"]),
                  str(summary["reference_solved"]), style="bold")
    return table


@click.command("conformance")
@click.argument("corpus", type=click.Path(file_okay=False, exists=True))
@click.option("--planner", default="gbfs", show_default=True)
@click.option("--validator", default="sct", show_default=True)
@click.option("--timeout", "timeout_s", type=float, default=30.0, show_default=True, help="Seconds per problem.")
@click.option("--out", "out", type=click.Path(dir_okay=False), default="runs/conformance.jsonl", show_default=True,
              help="JSONL log of per-problem records; an interrupted run resumes from it.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
def conformance_command(corpus, planner, validator, timeout_s, out, as_json) -> None:
    """Solve every problem of CORPUS (manifest.json, reference.json) and validate each plan."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from sct_sdk import default_sct
    from sct_sdk.corpus import read_corpus, run_corpus, summarise

    sct = default_sct()
    sct.planners.get(planner), sct.validators.get(validator)  # unknown names fail before any work
    total = len(read_corpus(corpus))
    console = Console(stderr=True)
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=console) as progress:
        bar = progress.add_task(f"{planner} on {corpus}", total=total)
        records = list(run_corpus(sct, corpus, out, planner=planner, timeout_s=timeout_s, validator=validator,
                                  on_record=lambda r: progress.advance(bar)))
    summary = summarise(records)
    console.print(_table(summary))
    if as_json:
        click.echo(json.dumps(summary, indent=2))
    else:
        ratio = summary["coverage_ratio"]
        click.echo(f"solved {summary['solved']}/{summary['problems']}, {summary['valid']} plans valid"
                   + (f", {ratio:.0%} of the reference planner's coverage" if ratio is not None else ""))

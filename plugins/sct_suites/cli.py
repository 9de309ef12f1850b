"""``sct suite list`` and ``sct suite build``: data on stdout, progress and tables on stderr."""

from __future__ import annotations

import json
import time
from pathlib import Path

import click

from sct_sdk.errors import SctError


def find_suite(sct, name: str):
    """The registered suite ``name`` (``SctError`` naming the installed ones)."""
    if name not in sct.suites:
        raise SctError(f"unknown suite '{name}' (available: {', '.join(sct.suites.names()) or 'none installed'})")
    return sct.suites.get(name)


def _stderr():
    from rich.console import Console

    return Console(stderr=True)


@click.group("suite")
def suite_group() -> None:
    """Evaluation suites: Blocksworld Classic/Hard/Align and the unseen domains."""


@suite_group.command("list")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
def list_command(as_json: bool) -> None:
    """List the installed suites."""
    from sct_sdk import default_sct

    rows = [{
        "name": s.name,
        "domains": [f.removesuffix(".pddl") for f in s.domain_files],
        "families": [f.name for f in s.families],
        "distribution": s.distribution,
        "lengths": [s.min_length, s.max_length],
        "default_n": s.default_n,
        "description": s.description,
    } for s in default_sct().suites]
    if as_json:
        click.echo(json.dumps(rows, indent=2))
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="sct suites")
    for column in ("name", "domain", "distribution", "lengths", "n", "description"):
        table.add_column(column)
    for r in rows:
        table.add_row(r["name"], ", ".join(r["domains"]), r["distribution"], f"{r['lengths'][0]}-{r['lengths'][1]}",
                      str(r["default_n"]), r["description"])
    Console().print(table)


def _validator(sct):
    """A function returning an error message for a plan that fails the ``sct`` validator."""
    if "sct" not in sct.validators:
        return None

    def check(task, plan):
        result = sct.validate(task, plan)
        if result.success:
            return None
        failure = result.first_failure
        return failure.reason if failure is not None else "goal not reached"

    return check


@suite_group.command("build")
@click.argument("name")
@click.option("--n", "n", type=click.IntRange(min=1), default=None, help="Number of tasks [default: the suite's, 200].")
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed (same seed, same files).")
@click.option("--out", type=click.Path(file_okay=False), default=None, help="Output folder [default: suites/NAME].")
@click.option("--min-length", type=click.IntRange(min=0), default=None, help="Least optimal plan length.")
@click.option("--max-length", type=click.IntRange(min=0), default=None, help="Greatest optimal plan length.")
@click.option("--bucket", default=None, help="Only this length bucket, e.g. 30+.")
@click.option("--no-plot", is_flag=True, help="Do not write distribution.png.")
@click.option("--json", "as_json", is_flag=True, help="Print the build summary as JSON.")
def build_command(name, n, seed, out, min_length, max_length, bucket, no_plot, as_json) -> None:
    """Build suite NAME: PDDL files, optimal plans, suite.jsonl and distribution.png.

    An interrupted build resumes when run again with the same options.
    Exit status: 0 built, 2 bad input (unknown suite, impossible length target).
    """
    from sct_sdk import default_sct
    from sct_sdk.progress import show_progress

    from .export import SuiteWriter, plot_distribution

    sct = default_sct()
    suite = find_suite(sct, name)
    if min_length is not None or max_length is not None or bucket is not None:
        suite = suite.with_options(min_length=min_length, max_length=max_length, bucket=bucket)
    n = suite.default_n if n is None else n
    out_dir = Path(out) if out is not None else Path("suites") / suite.name
    writer = SuiteWriter(sct, suite, out_dir, seed)
    started = time.perf_counter()
    console = _stderr()
    with show_progress(sct, console):
        report = writer.build(n, validate=_validator(sct))
    elapsed = time.perf_counter() - started
    plot = None if no_plot else plot_distribution(report.rows, suite, out_dir / "distribution.png")
    _print_summary(console, suite, report.rows, elapsed, report.reused)
    summary = {
        "suite": suite.name, "n": len(report.rows), "seed": seed, "out": str(out_dir),
        "counts": {b.label: report.counts().get(b.label, 0) for b in suite.buckets},
        "reused": report.reused, "time_s": round(elapsed, 3),
        "jsonl": str(out_dir / "suite.jsonl"), "plot": str(plot) if plot else None,
    }
    click.echo(json.dumps(summary, indent=2) if as_json else summary["jsonl"])


def _print_summary(console, suite, rows: list[dict], elapsed: float, reused: int) -> None:
    from rich.table import Table

    console.print(f"{suite.name}: {len(rows)} tasks in {elapsed:.1f} s" + (f" ({reused} resumed)" if reused else ""))
    table = Table()
    for column in ("bucket", "tasks", "min", "mean", "max"):
        table.add_column(column, justify="right")
    for b in suite.buckets:
        lengths = [r["optimal_length"] for r in rows if r["bucket"] == b.label]
        if lengths:
            table.add_row(b.label, str(len(lengths)), str(min(lengths)), f"{sum(lengths) / len(lengths):.1f}", str(max(lengths)))
        else:
            table.add_row(b.label, "0", "-", "-", "-")
    console.print(table)

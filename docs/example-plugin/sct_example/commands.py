"""The ``sct bfs`` command: solve a PDDL task with the breadth-first planner."""

from __future__ import annotations

import sys

import click

from .json_plan import write_json_plan


@click.command("bfs")
@click.argument("domain", type=click.Path(exists=True, dir_okay=False))
@click.argument("problem", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the plan as JSON instead of an IPC plan.")
@click.option("--timeout", type=float, default=60.0, show_default=True, help="Seconds before giving up.")
def bfs(domain: str, problem: str, as_json: bool, timeout: float) -> None:
    """Find a shortest plan for DOMAIN and PROBLEM by breadth-first search."""
    from sct_sdk import default_sct

    sct = default_sct()
    result = sct.solve(sct.load_task(domain, problem), planner="breadth-first", timeout_s=timeout)
    if not result.solved:
        click.echo(f"bfs: {result.status.value} after {result.expanded} expansions {result.message}".rstrip(),
                   err=True)
        sys.exit(1)
    if as_json:
        click.echo(write_json_plan(result.plan))
        return
    for step in result.plan:
        click.echo(str(step))
    click.echo(f"; cost = {result.cost:g} ({len(result.plan)} steps, {result.expanded} expansions)")

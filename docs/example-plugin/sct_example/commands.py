"""The ``sct bfs`` command: solve a PDDL task with the breadth-first planner."""

from __future__ import annotations

import sys

import click

from sct_sdk.planners import SolveStatus

from .json_plan import write_json_plan

#: the exit status of ``sct solve``: 0 solved, 1 proven unsolvable, 3 out of time or memory, 2 otherwise
EXIT_STATUS = {SolveStatus.SOLVED: 0, SolveStatus.UNSOLVABLE: 1, SolveStatus.TIMEOUT: 3, SolveStatus.MEMORY: 3}


@click.command("bfs")
@click.argument("domain", type=click.Path(exists=True, dir_okay=False))
@click.argument("problem", type=click.Path(exists=True, dir_okay=False))
@click.option("--json", "as_json", is_flag=True, help="Print the plan as JSON instead of an IPC plan.")
@click.option("--timeout", type=float, default=60.0, show_default=True, help="Seconds of search.")
def bfs(domain: str, problem: str, as_json: bool, timeout: float) -> None:
    """Find a shortest plan for DOMAIN and PROBLEM by breadth-first search."""
    from sct_sdk import default_sct

    sct = default_sct()
    result = sct.solve(sct.load_task(domain, problem), planner="breadth-first", timeout_s=timeout)
    if not result.solved:
        click.echo(f"bfs: {result.status.value} after {result.expanded} expansions. {result.message}".rstrip(),
                   err=True)
        sys.exit(EXIT_STATUS.get(result.status, 2))
    if as_json:
        click.echo(write_json_plan(result.plan))
        return
    for step in result.plan:
        click.echo(str(step))
    click.echo(f"; cost = {result.cost:g} ({len(result.plan)} steps, {result.expanded} expansions)")

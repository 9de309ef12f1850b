"""The planning commands: ``sct plugins``, ``sct solve`` and ``sct validate``."""

from __future__ import annotations

import json
import sys
from typing import TYPE_CHECKING

import click

from sct_sdk.errors import SctError, clip

if TYPE_CHECKING:  # the SDK's data model loads when a command runs, not for ``sct --help``
    from sct_sdk.planners import SearchResult
    from sct_sdk.validators import ValidationResult

#: ``sct solve`` exit codes by status (``SolveStatus`` values); errors exit 2 like every bad input.
SOLVE_EXIT_CODES = {"solved": 0, "unsolvable": 1, "timeout": 3, "memory-limit": 3, "error": 2}


def _sct():
    from sct_sdk import default_sct

    return default_sct()


def _read_text(path: str) -> str:
    """The text of ``path`` (``-``: standard input); bytes that are not UTF-8 become U+FFFD."""
    from sct_sdk.files import read_text

    return sys.stdin.read() if path == "-" else read_text(path, errors="replace")


def _emit_json(data: object) -> None:
    click.echo(json.dumps(data, indent=2))


@click.command("plugins")
@click.option("--json", "as_json", is_flag=True, help="Print JSON instead of a table.")
def plugins_command(as_json: bool) -> None:
    """List installed plugins with their versions and hooks."""
    from sct_sdk.plugins import plugin_records

    records = plugin_records(_sct().pm)
    if as_json:
        _emit_json([r.to_dict() for r in records])
        return
    from rich.console import Console
    from rich.table import Table

    table = Table(title="sct plugins")
    for column in ("name", "version", "distribution", "hooks"):
        table.add_column(column)
    for r in records:
        table.add_row(r.name, r.version or "-", r.distribution or "-", ", ".join(r.hooks))
    Console().print(table)


def solve_result_dict(result: SearchResult) -> dict:
    """The JSON form of a planner result (``sct solve --json``)."""
    plan = [str(s) for s in result.plan] if result.plan is not None else None
    return {
        "status": result.status.value,
        "plan": plan,
        "length": len(plan) if plan is not None else None,
        "cost": result.cost,
        "time_s": round(result.time_s, 6),
        "expanded": result.expanded,
        "planner": result.planner,
        "message": result.message,
        "phase": result.phase,
    }


@click.command("solve")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--planner", default="gbfs", show_default=True, help="Planner name (see `sct plugins`).")
@click.option("--optimal", is_flag=True, help="Ask for a plan of minimal cost.")
@click.option("--timeout", "timeout_s", type=float, default=60.0, show_default=True,
              help="Seconds for the whole run: parsing, grounding and search.")
@click.option("--memory-limit", "memory_limit_mb", type=int, default=None,
              help="Megabytes of resident memory for the whole process.")
@click.option("--json", "as_json", is_flag=True,
              help="Print JSON (status, plan, length, time_s, expanded, message, phase).")
def solve_command(domain, problem, planner, optimal, timeout_s, memory_limit_mb, as_json) -> None:
    """Solve a PDDL problem; print the plan in IPC format.

    The limits hold for the whole run, parsing and grounding included; past one the run
    stops with a line naming the phase (``time limit during grounding after 30.0 s``).

    Exit status: 0 solved, 1 proven unsolvable, 3 time or memory limit, 2 bad input.
    """
    from sct_sdk.budget import Budget, LimitExceeded, backstops
    from sct_sdk.planners import limit_result

    sct = _sct()
    sct.planners.get(planner)  # an unknown name is bad input, before any time counts
    budget = Budget(timeout_s, memory_limit_mb)
    try:
        with budget.activate(), backstops(budget):
            try:
                with budget.phase("parsing"):
                    task = sct.load_task(domain, problem)
                result = sct.solve(task, planner=planner, optimal=optimal, timeout_s=timeout_s,
                                   memory_limit_mb=memory_limit_mb)
            except LimitExceeded:
                raise
            except (SctError, MemoryError):
                if budget.stopped is None:
                    raise
                raise budget.stopped.copy() from None  # a limit met in code that wrapped it (a parser)
    except LimitExceeded as exc:
        result = limit_result(exc, planner)
    except MemoryError:  # between phases
        phase = budget.phase_name or budget.last_phase
        result = limit_result(LimitExceeded("memory-limit", phase, budget.elapsed(), limit_mb=memory_limit_mb), planner)
    if as_json:
        _emit_json(solve_result_dict(result))
    elif result.solved:
        for step in result.plan:
            click.echo(str(step))
        click.echo(f"; cost = {result.cost:g} ({len(result.plan)} steps, {result.expanded} expanded, {result.time_s:.3f} s)")
    elif result.status.value in ("timeout", "memory-limit"):
        click.echo(f"sct solve: {result.message or result.status.value}", err=True)
    else:
        click.echo(f"{result.status.value}: {result.message or 'no plan found'}", err=True)
    if result.status.value == "error" and not as_json:
        raise SctError(result.message or f"planner '{planner}' failed")
    sys.exit(SOLVE_EXIT_CODES[result.status.value])


def describe_validation(result: ValidationResult) -> list[str]:
    """Human-readable lines for a validation result."""
    lines = []
    failure = result.first_failure
    if failure is not None:
        lines.append(f"step {failure.index + 1} {clip(str(failure.action))}: {failure.reason}")
        lines += [f"  unsatisfied: {lit}" for lit in failure.unsatisfied]
    if result.goal_reached:
        lines.append("goal reached" if result.valid else "goal reached before the invalid step")
    else:
        lines.append("goal not reached; missing: " + " ".join(result.missing_goals))
    verdict = "success" if result.success else "failure"
    lines.append(
        f"{verdict}: {result.executed}/{result.steps} steps valid, cost {result.cost:g}, "
        f"progress score {result.progress_score:.3f}, goal fraction {result.goal_fraction:.3f}"
    )
    return lines


@click.command("validate")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False))
@click.argument("plan", type=click.Path(dir_okay=False, allow_dash=True))
@click.option("--validator", default="sct", show_default=True, help="Validator name.")
@click.option("--json", "as_json", is_flag=True, help="Print the verdict as JSON.")
def validate_command(domain, problem, plan, validator, as_json) -> None:
    """Validate PLAN (IPC plan file, list format, or text with <FINAL>...</FINAL>; - for stdin).

    Exit status: 0 every step valid and goal reached, 1 otherwise, 2 bad input.
    """
    sct = _sct()
    task = sct.load_task(domain, problem)
    parsed = sct.parse_plan(_read_text(plan), task)
    result = sct.validate(task, parsed, validator=validator)
    if as_json:
        _emit_json(result.to_dict())
    else:
        for line in describe_validation(result):
            click.echo(line)
    sys.exit(0 if result.success else 1)

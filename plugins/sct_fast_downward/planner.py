"""``FastDownwardPlanner``: the sct planner contract over the Fast Downward driver."""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError
from sct_sdk.model import Task
from sct_sdk.planners import SearchResult, SolveOptions, SolveStatus

from .driver import OPTIMAL_ARGS, SATISFICING_ARGS, DriverRun, run_driver
from .output import log_figures, parse_sas_plan, status_of, tail

if TYPE_CHECKING:
    from sct_sdk.host import Sct


class FastDownwardPlanner:
    """Fast Downward: LAMA's first iteration (``lama-first``), or A* with LM-cut when optimal.

    Each call runs the driver in its own temporary directory, so calls may run in parallel.
    Search traces and several plans are not available from Fast Downward.  The task goes to
    the driver as written by ``sct``'s PDDL writers (``Sct.write_domain``, ``Sct.write_problem``).
    """

    name = "fast-downward"
    supports_optimal = True

    def __init__(self, sct: "Sct"):
        self.sct = sct

    def solve(self, task: Task, options: SolveOptions) -> SearchResult:
        _refuse_unsupported(options)
        sct = self.sct
        with tempfile.TemporaryDirectory(prefix="sct-fd-") as workdir:
            run = run_driver(
                Path(workdir), sct.write_domain(task.domain), sct.write_problem(task.problem, task.domain),
                optimal=options.optimal, timeout_s=options.timeout_s, memory_limit_mb=options.memory_limit_mb,
            )
        return _result(task, options, run)


def _refuse_unsupported(options: SolveOptions) -> None:
    if options.trace:
        raise SctError("the 'fast-downward' planner cannot record search traces; use planner 'gbfs' for trace=True")
    if options.n_plans > 1:
        raise SctError(f"the 'fast-downward' planner returns one plan (asked for {options.n_plans}); "
                       "use planner 'gbfs' for several plans")


def _result(task: Task, options: SolveOptions, run: DriverRun) -> SearchResult:
    status = status_of(run.exit_code, run.stderr)
    figures = log_figures(run.stdout)
    stats = {
        "configuration": " ".join(OPTIMAL_ARGS if options.optimal else SATISFICING_ARGS),
        "exit_code": run.exit_code,
        **figures,
    }
    common = {"planner": "fast-downward", "expanded": int(figures.get("expanded", 0)),
              "generated": int(figures.get("generated", 0)), "time_s": run.wall_s, "stats": stats}
    if status is SolveStatus.SOLVED:
        if run.plan_text is None:
            return SearchResult(SolveStatus.ERROR, message="Fast Downward reported success but wrote no plan", **common)
        plan, cost = parse_sas_plan(run.plan_text, _task_names(task))
        return SearchResult(status, plan=plan, plans=(plan,), cost=cost if cost is not None else float(len(plan)),
                            **common)
    return SearchResult(status, message=_message(status, run, options), **common)


def _message(status: SolveStatus, run: DriverRun, options: SolveOptions) -> str:
    if run.timed_out:
        return f"Fast Downward did not finish within {options.timeout_s:.3g} s (killed)"
    if status is SolveStatus.UNSOLVABLE:
        return f"Fast Downward exhausted its search space without a plan (exit code {run.exit_code})"
    if status is SolveStatus.MEMORY:
        limit = f" of {options.memory_limit_mb} MB" if options.memory_limit_mb else ""
        return f"Fast Downward ran out of memory{limit} (exit code {run.exit_code})"
    if status is SolveStatus.TIMEOUT:
        return f"Fast Downward ran out of time (exit code {run.exit_code})"
    detail = tail(run.stderr) or tail(run.stdout)
    return f"Fast Downward failed (exit code {run.exit_code}):\n{detail}"


def _task_names(task: Task) -> dict[str, str]:
    """Lower-cased action and object names -> their spelling in ``task``."""
    names = {name.lower(): name for name in task.domain.actions}
    names.update({name.lower(): name for name in task.objects})
    return names

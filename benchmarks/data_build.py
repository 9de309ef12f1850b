"""Training-data generation speed: the paper-size dataset, and the planner swapped for peers.

    python benchmarks/data_build.py [--workers 2] [--compare-n 120] [--timeout 10]

1. Builds the paper's training mix (3,048 Hard + 2,038 Reorder + 719 Align training problems
   and 647 held out: 6,452 problems) with certified plans, 25% planner plans and the symbolic
   CoT, on ``--workers`` worker processes, from an empty folder; prints wall and CPU time.
2. Generates the same problems of a smaller mix (``--compare-n`` training problems, same
   buckets), with every target plan made by the planner (``suboptimal=1``, plan-only rows),
   once per planner: sct ``gbfs``, Fast Downward ``lama-first`` (``fast-downward`` plugin, one
   process per problem) and pyperplan (GBFS + hFF, in the worker process, defined below as a
   planner plugin).  A planner that fails or passes ``--timeout`` leaves the certified plan in
   the row (counted as not planned).  Rates are problems with plans per second.
"""

from __future__ import annotations

import argparse
import resource
import signal
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from harness import console, print_table

from sct_sdk import hookimpl
from sct_sdk.model import Plan, Step, Task
from sct_sdk.planners import SearchResult, SolveOptions, SolveStatus


class PyperplanPlanner:
    """pyperplan as an sct planner: PDDL written to a temporary folder, GBFS with hFF.

    pyperplan does not read ``:equality``, so it gets the domain without (in)equality
    preconditions; a plan the real domain refuses is reported as an error (none was seen).
    """

    name = "pyperplan"
    supports_optimal = False

    def solve(self, task: Task, options: SolveOptions) -> SearchResult:
        import logging

        from pyperplan import planner
        from pyperplan.heuristics.relaxation import hFFHeuristic
        from pyperplan.search import greedy_best_first_search
        from sct_pddl import write_domain, write_problem

        logging.disable(logging.INFO)
        started = time.perf_counter()
        with tempfile.TemporaryDirectory(prefix="sct-pyperplan-") as workdir:
            domain, problem = Path(workdir, "domain.pddl"), Path(workdir, "problem.pddl")
            domain.write_text(write_domain(_without_equality(task.domain)))
            problem.write_text(write_problem(task.problem, task.domain))
            signal.signal(signal.SIGALRM, _timeout)
            signal.setitimer(signal.ITIMER_REAL, options.timeout_s or 0)
            try:
                solution = planner.search_plan(str(domain), str(problem), greedy_best_first_search, hFFHeuristic)
            except TimeoutError:
                return SearchResult(SolveStatus.TIMEOUT, self.name, time_s=time.perf_counter() - started)
            finally:
                signal.setitimer(signal.ITIMER_REAL, 0)
        if solution is None:
            return SearchResult(SolveStatus.UNSOLVABLE, self.name, time_s=time.perf_counter() - started)
        steps = tuple(Step(*_split(op.name)) for op in solution)
        from sct_sdk import default_sct

        if not default_sct().validate(task, Plan(steps)).success:
            return SearchResult(SolveStatus.ERROR, self.name, message="plan refused by the real domain")
        return SearchResult(SolveStatus.SOLVED, self.name, plan=Plan(steps), plans=(Plan(steps),),
                            cost=float(len(steps)), time_s=time.perf_counter() - started)


def _without_equality(domain):
    actions = {name: replace(a, precondition=replace(a.precondition, equal=(), not_equal=()))
               for name, a in domain.actions.items()}
    return replace(domain, actions=actions, requirements=tuple(r for r in domain.requirements if r != ":equality"))


def _timeout(signum, frame):
    raise TimeoutError


def _split(name: str) -> tuple[str, tuple[str, ...]]:
    head, *args = name.strip("()").split()
    return head, tuple(args)


@hookimpl
def sct_register_planners(register):
    register(PyperplanPlanner())


def cpu_s() -> float:
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def timed_build(config, workers: int) -> tuple[float, float, object]:
    import importlib

    from sct_data import build_dataset
    from sct_sdk import Sct, create_plugin_manager

    sct = Sct(create_plugin_manager(plugins=[importlib.import_module(name) for name in config.plugins]))
    with tempfile.TemporaryDirectory(prefix="bench-data-") as out:
        wall, cpu = time.perf_counter(), cpu_s()
        result = build_dataset(sct, out, config, workers=workers)
        return time.perf_counter() - wall, cpu_s() - cpu, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--compare-n", type=int, default=120)
    parser.add_argument("--timeout", type=float, default=10.0)
    parser.add_argument("--skip-paper", action="store_true", help="only the planner comparison")
    args = parser.parse_args()

    from sct_data import PAPER_MIX, BuildConfig

    if not args.skip_paper:
        wall, cpu, result = timed_build(BuildConfig(), args.workers)
        rows = result.rows
        planned = sum(r["plan_source"] == "planner" for r in rows)
        print_table(f"Paper-size training set ({len(rows)} problems, symbolic CoT) on {args.workers} workers",
                    ["problems", "train", "held out", "planner plans", "duplicates redrawn", "wall", "CPU",
                     "problems/s"],
                    [[str(len(rows)), str(sum(r["split"] == "train" for r in rows)),
                      str(sum(r["split"] == "held_out" for r in rows)), str(planned), str(result.rerolled),
                      f"{wall:.1f} s", f"{cpu:.1f} s", f"{len(rows) / wall:.0f}"]])

    mix = PAPER_MIX.scaled(args.compare_n)
    table = []
    base = None
    for planner in ("gbfs", "fast-downward", "pyperplan"):
        config = BuildConfig(mix=mix, cot="none", planner=planner, suboptimal=1.0, planner_max_length=10_000,
                             planner_timeout_s=args.timeout, plugins=("data_build",))
        wall, cpu, result = timed_build(config, args.workers)
        rows = result.rows
        planned = [r for r in rows if r["plan_source"] == "planner"]
        rate = len(planned) / wall
        base = base or rate
        extra = sum(r["plan_length"] - r["optimal_length"] for r in planned)
        table.append([planner, str(len(rows)), str(len(planned)), f"{wall:.1f} s", f"{cpu:.1f} s", f"{rate:.1f}",
                      f"{base / rate:.1f}x" if rate else "-",
                      f"{extra / max(1, sum(r['optimal_length'] for r in planned)) * 100:.0f}%"])
    print_table(f"Same problems ({len(rows)}), every plan from the planner, {args.workers} workers, "
                f"timeout {args.timeout:g} s",
                ["planner", "problems", "planned", "wall", "CPU", "problems with plans/s", "gbfs rate / rate",
                 "steps above optimal"], table)
    console.print(f"machine load while measuring: {' '.join(f'{x:.1f}' for x in __import__('os').getloadavg())}")


if __name__ == "__main__":
    main()

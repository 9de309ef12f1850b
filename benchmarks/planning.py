"""Planning speed on random Blocksworld: sct in-process vs Fast Downward, pyperplan, unified-planning.

    python benchmarks/planning.py [--quick]

Per problem (8-100 blocks, seeded), the median wall time of
- sct: ``Sct().load_task`` + ``Sct().solve(task, planner="gbfs")`` in-process (parse, ground, search),
- Fast Downward ``--alias lama-first`` as a whole process (how FD is used),
- pyperplan as a library (parse, ground, GBFS with hFF), up to 30 blocks,
- unified-planning: PDDLReader + OneshotPlanner("fast-downward"), up to 30 blocks,
then per size the FD/sct time ratios and the plan lengths of both, and, for 20 and 100
blocks, grounding time of ``sct_sdk.grounding.compile_task`` vs FD's translator and
pyperplan's grounder. Plans are checked with VAL. Ratios are peer time / sct time.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from sct_suites import random_blocks
import peers
from harness import (
    Measured,
    console,
    fmt_s,
    median_of,
    print_table,
    ratio,
    run_isolated,
    time_call,
)

from sct_sdk import Sct

SIZES = (8, 12, 16, 20, 30, 50, 100)
#: above this many blocks pyperplan (already past its limit at 30) and unified-planning (FD
#: again, plus its own overhead) are not run, and runs get ``--scale-timeout``
PEERS_UP_TO = 30
#: grounding is timed on these sizes (seed 0)
GROUNDING_SIZES = (20, 100)
GROUNDING_TARGETS = {20: "< 20 ms", 100: "<= 0.4 s"}


def sct_solve(sct: Sct, domain: Path, problem: Path, timeout_s: float) -> tuple[str, list[str], dict]:
    """Parse, ground and search in this process: the status, the plan as IPC lines, and the
    time split (parse, then the planner's own grounding/search figures)."""
    start = time.perf_counter()
    task = sct.load_task(domain, problem)
    parse_s = time.perf_counter() - start
    result = sct.solve(task, planner="gbfs", timeout_s=timeout_s)
    split = {"parse_s": parse_s, "expanded": result.expanded,
             **{k: v for k, v in result.stats.items() if k in ("grounding_s", "search_s")}}
    return result.status.value, [str(step) for step in result.plan] if result.plan else [], split


def plan_valid(domain: Path, problem: Path, lines: list[str]) -> bool:
    plan_file = problem.with_suffix(".plan")
    plan_file.write_text("\n".join(lines) + "\n")
    return peers.val_validate(domain, problem, plan_file)


def measure_sct(sct: Sct, domain: Path, problem: Path, args, timeout_s: float) -> Measured:
    measured = median_of(args.repeat, lambda: run_isolated(sct_solve, sct, domain, problem, timeout_s,
                                                           timeout_s=timeout_s + 5))
    if measured.ok and measured.value[0] != "solved":
        return Measured(None, note=measured.value[0])
    return measured


def planning_rows(sct: Sct | None, workdir: Path, args) -> tuple[list[list[str]], list[list[str]], dict, dict]:
    """The comparison rows, per problem the split of sct's time (its last run), and per size
    the FD/sct time ratios and the (sct, FD) plan lengths of the problems both solved."""
    rows, split_rows = [], []
    fd_over_sct: dict[int, list[float]] = {}
    lengths: dict[int, list[tuple[int, int]]] = {}
    skipped = Measured(None, note="not run")
    for n_blocks in args.sizes:
        timeout_s = args.timeout if n_blocks <= PEERS_UP_TO else args.scale_timeout
        for seed in range(args.seeds):
            domain, problem = random_blocks.write_problem(workdir, n_blocks, seed)
            ours = measure_sct(sct, domain, problem, args, timeout_s) if sct else Measured(None, note="no sct planner")
            fd = median_of(args.repeat, partial(peers.fast_downward_process, domain, problem, timeout_s))
            pyperplan = up = skipped
            if n_blocks <= PEERS_UP_TO:
                pyperplan = median_of(args.repeat, partial(
                    run_isolated, peers.pyperplan_gbfs_hff, domain, problem, timeout_s=timeout_s))
                up = median_of(args.repeat, partial(
                    run_isolated, peers.unified_planning_fd, domain, problem, timeout_s=timeout_s))
            ours_valid = "-" if not ours.ok else ("yes" if plan_valid(domain, problem, ours.value[1]) else "NO")
            if ours.ok and fd.ok:
                fd_over_sct.setdefault(n_blocks, []).append(fd.seconds / ours.seconds)
                lengths.setdefault(n_blocks, []).append((len(ours.value[1]), len(fd.value)))
            if ours.ok:
                split = ours.value[2]
                split_rows.append([f"{n_blocks} blocks, seed {seed}", fmt_s(split["parse_s"]),
                                   fmt_s(split.get("grounding_s")), fmt_s(split.get("search_s")),
                                   str(split["expanded"])])
            rows.append([
                f"{n_blocks} blocks, seed {seed}",
                fmt_s(ours.seconds, ours.note), str(len(ours.value[1])) if ours.ok else "-", ours_valid,
                fmt_s(fd.seconds, fd.note), str(len(fd.value)) if fd.ok else "-", ratio(fd.seconds, ours.seconds),
                fmt_s(pyperplan.seconds, pyperplan.note), ratio(pyperplan.seconds, ours.seconds),
                fmt_s(up.seconds, up.note), ratio(up.seconds, ours.seconds),
            ])
    return rows, split_rows, fd_over_sct, lengths


def print_ratios(fd_over_sct: dict[int, list[float]], lengths: dict[int, list[tuple[int, int]]]) -> None:
    for n_blocks, ratios in fd_over_sct.items():
        pairs = lengths[n_blocks]
        ours, theirs = sum(p[0] for p in pairs), sum(p[1] for p in pairs)
        console.print(f"{n_blocks} blocks: FD lama-first / sct per problem: "
                      + ", ".join(f"{r:.1f}x" for r in ratios) + f" (median {statistics.median(ratios):.1f}x); "
                      + "plan lengths sct/FD: " + ", ".join(f"{a}/{b}" for a, b in pairs)
                      + f" (total {ours}/{theirs} = {ours / theirs:.2f})")


def grounding_rows(sct: Sct, workdir: Path, args, n_blocks: int) -> list[list[str]]:
    """Grounding ``n_blocks`` blocks: sct's compile_task vs FD's translator and pyperplan's grounder."""
    domain, problem = random_blocks.write_problem(workdir, n_blocks, 0)
    task = sct.load_task(domain, problem)
    rows = []
    try:
        from sct_sdk.grounding import compile_task
    except ImportError as exc:
        ours_s, ours_note = None, f"unavailable ({exc})"
    else:
        ours_s, compiled = time_call(lambda: compile_task(task), args.repeat * 4)
        ours_note = f"{compiled.n_operators} operators"
    rows.append(["sct compile_task (in-process)", fmt_s(ours_s, ours_note), ours_note, "1.0x" if ours_s else "-",
                 GROUNDING_TARGETS.get(n_blocks, "")])
    fd_translate = median_of(args.repeat, lambda: _fd_translate_measure(domain, problem, args.scale_timeout))
    rows.append(["Fast Downward translator (log)", fmt_s(fd_translate.seconds, fd_translate.note),
                 f"{fd_translate.value} operators" if fd_translate.ok else "-", ratio(fd_translate.seconds, ours_s), ""])
    parsed = peers.pyperplan_parse(domain, problem)
    pp_s, pp_ops = time_call(lambda: peers.pyperplan_ground(parsed), args.repeat * 4)
    rows.append(["pyperplan ground (in-process, parsed)", fmt_s(pp_s), f"{pp_ops} operators", ratio(pp_s, ours_s), ""])
    return rows


def _fd_translate_measure(domain: Path, problem: Path, timeout_s: float) -> Measured:
    """FD's translator wall time as its own log reports it (the value: its operator count)."""
    import re
    import subprocess

    with tempfile.TemporaryDirectory(prefix="bench-fd-") as workdir:
        done = subprocess.run([sys.executable, str(peers.fast_downward_driver()), "--translate",
                               str(domain), str(problem)], cwd=workdir, capture_output=True, text=True,
                              timeout=timeout_s)
    seconds = re.search(r"^Done! \[[\d.]+s CPU, ([\d.]+)s wall-clock\]", done.stdout, re.MULTILINE)
    operators = re.search(r"^Translator operators: (\d+)", done.stdout, re.MULTILINE)
    if not seconds:
        return Measured(None, note=f"exit {done.returncode}")
    return Measured(float(seconds.group(1)), int(operators.group(1)) if operators else None)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one seed, 1 repeat, 10 s limit")
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--timeout", type=float, default=30.0, help="per run, seconds")
    parser.add_argument("--scale-timeout", type=float, default=300.0,
                        help=f"per run above {PEERS_UP_TO} blocks (FD takes minutes at 100), seconds")
    args = parser.parse_args(argv)
    if args.quick:
        args.seeds, args.repeat, args.timeout, args.scale_timeout = 1, 1, 10.0, 60.0
    sct = Sct()
    has_gbfs = "gbfs" in sct.planners
    if has_gbfs:  # load the planner's lazy imports once, outside the timed children
        with tempfile.TemporaryDirectory() as warm:
            sct_solve(sct, *random_blocks.write_problem(Path(warm), 4, 0), 10)
    else:
        console.print(f"[yellow]no 'gbfs' planner installed (planners: {sct.planners.names()}): peers only[/]")
    with tempfile.TemporaryDirectory(prefix="bench-blocks-") as tmp:
        workdir = Path(tmp)
        rows, split_rows, fd_over_sct, lengths = planning_rows(sct if has_gbfs else None, workdir, args)
        print_table(
            f"Random Blocksworld: median wall time over {args.repeat} run(s), limit {args.timeout:g} s "
            f"({args.scale_timeout:g} s above {PEERS_UP_TO} blocks)",
            ["problem", "sct gbfs", "len", "VAL", "FD lama-first", "len", "FD/sct",
             "pyperplan", "pp/sct", "unified-planning", "UP/sct"],
            rows,
            caption="sct: in-process parse+ground+search; FD: whole process; pyperplan: library GBFS+hFF; "
                    f"UP: PDDLReader + OneshotPlanner(fast-downward) (both up to {PEERS_UP_TO} blocks). "
                    "Targets: FD/sct >= 3x at 20 blocks, >= 5x at 30, 50 and 100 blocks.",
        )
        print_ratios(fd_over_sct, lengths)
        print_table("Where sct's time goes (last run)", ["problem", "parse", "ground", "search", "expanded"],
                    split_rows)
        for n_blocks in GROUNDING_SIZES:
            print_table(f"Grounding {n_blocks} blocks (seed 0)", ["grounder", "time", "size", "peer/sct", "target"],
                        grounding_rows(sct, workdir, args, n_blocks))


if __name__ == "__main__":
    main()

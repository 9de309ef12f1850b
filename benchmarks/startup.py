"""Start-up (issue 13): whole processes of sct beside Fast Downward and VAL, in the same run.

    python benchmarks/startup.py [--repeat 5]

Each row is the median wall time of ``--repeat`` runs of one whole process (interpreter start,
imports, plugin loading, the work, exit), its peer run right after it each time (paired):

- ``python -c pass`` (the interpreter alone), ``python -c "import sct_sdk"``, ``sct --help``;
- ``sct solve`` on a random 20-block Blocksworld problem (seed 0) with its domain's tarski
  verdict remembered (``SCT_CACHE_DIR``: every run after the first), and cold (a fresh cache
  directory each run: tarski loads and checks the domain), beside Fast Downward
  ``--alias lama-first`` as a whole process (the driver, the translator, the search);
- ``sct validate`` of a 40-step plan (benchmarks/validation.py's 14-block problem, FD's plan)
  beside VAL's ``Validate``.

The processes get byte-code caching (``PYTHONPYCACHEPREFIX`` in a temporary folder, warmed by
one untimed run of each command), as an installed sct and FD have it; ``PYTHONDONTWRITEBYTECODE``
in the caller's environment would otherwise recompile every module on every run.
Ratios are peer time / sct time (> 1: sct is faster).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import peers
from harness import console, fmt_s, print_table, ratio
from validation import forty_step_problem

from sct_suites import random_blocks

N_BLOCKS = 20


def sct_command() -> list[str]:
    script = Path(sys.executable).parent / "sct"
    return [str(script)] if script.exists() else [sys.executable, "-m", "sct_cli"]


def timed(cmd: list[str], env: dict[str, str], cwd: str | None = None, ok=(0,)) -> float:
    """Wall time of one whole process, run in ``cwd`` (default: the benchmark's folder, never the
    checkout: ``python -c`` would import the checkout's packages from its working directory)."""
    start = time.perf_counter()
    done = subprocess.run(cmd, env=env, cwd=cwd or env["SCT_BENCH_DIR"], capture_output=True, text=True, timeout=300)
    seconds = time.perf_counter() - start
    if done.returncode not in ok:
        raise SystemExit(f"{' '.join(cmd)} exited {done.returncode}: {done.stderr[-500:]}")
    return seconds


def paired(repeat: int, *runs) -> list[float | None]:
    """Medians of ``repeat`` runs of each of ``runs`` (``None`` entries skipped), alternated."""
    times: list[list[float]] = [[] for _ in runs]
    for _ in range(repeat):
        for run, out in zip(runs, times):
            if run is not None:
                out.append(run())
    return [statistics.median(t) if t else None for t in times]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--compare-tree", type=Path, default=None,
                        help="also time the same sct commands with the sct_sdk, plugins/ and cli/ of this folder "
                             "first on PYTHONPATH (another revision), paired in the same runs")
    args = parser.parse_args(argv)
    sct = sct_command()
    fd_driver = str(peers.fast_downward_driver())
    validate = str(peers.validate_binary())
    with tempfile.TemporaryDirectory(prefix="bench-startup-") as tmp:
        work = Path(tmp)
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        env.update(PYTHONPYCACHEPREFIX=str(work / "pyc"), SCT_CACHE_DIR=str(work / "cache"), SCT_BENCH_DIR=str(work))
        other_env = None
        if args.compare_tree is not None:
            tree = args.compare_tree.resolve()
            other_env = {**env, "PYTHONPYCACHEPREFIX": str(work / "pyc-other"), "SCT_CACHE_DIR": str(work / "cache-other"),
                         "PYTHONPATH": os.pathsep.join(str(tree / d) for d in (".", "plugins", "cli"))}
        for folder in ("bw20", "bw14", "fd"):
            (work / folder).mkdir()
        domain, problem = random_blocks.write_problem(work / "bw20", N_BLOCKS, 0)
        d40, p40, plan40 = forty_step_problem(work / "bw14")
        plan_file = work / "plan40.txt"
        plan_file.write_text("\n".join(plan40) + "\n")
        fd_dir = work / "fd"
        fd = [sys.executable, fd_driver, "--alias", "lama-first", str(domain), str(problem)]
        commands = {
            "bare": [sys.executable, "-c", "pass"],
            "import": [sys.executable, "-c", "import sct_sdk"],
            "help": [*sct, "--help"],
            "solve": [*sct, "solve", str(domain), str(problem)],
            "validate": [*sct, "validate", str(d40), str(p40), str(plan_file)],
        }
        for cmd in [*commands.values(), fd]:  # byte code written, the domains' tarski verdicts remembered
            timed(cmd, env, cwd=str(fd_dir))
            if other_env is not None:
                timed(cmd, other_env, cwd=str(fd_dir))
        cold_runs = iter(range(10_000))

        def cold(environment):
            return lambda: timed(commands["solve"], {**environment, "SCT_CACHE_DIR": str(work / f"cold-{next(cold_runs)}")})

        def runner(name, environment):
            return None if environment is None else (lambda: timed(commands[name], environment))

        val = lambda: timed([validate, str(d40), str(p40), str(plan_file)], env)
        fd_run = lambda: timed(fd, env, cwd=str(fd_dir))
        bare, = paired(args.repeat, runner("bare", env))
        imp, imp_o = paired(args.repeat, runner("import", env), runner("import", other_env))
        help_s, help_o = paired(args.repeat, runner("help", env), runner("help", other_env))
        solve_s, solve_o, fd_s = paired(args.repeat, runner("solve", env), runner("solve", other_env), fd_run)
        cold_s, cold_o, fd_s2 = paired(args.repeat, cold(env), None if other_env is None else cold(other_env), fd_run)
        validate_s, validate_o, val_s = paired(args.repeat, runner("validate", env), runner("validate", other_env), val)
    fd_med = statistics.median([fd_s, fd_s2])
    columns = ["command", "sct", "peer", "peer time", "peer/sct (target)"]
    if other_env is not None:
        columns += ["compared tree", "tree/sct"]

    def row(label, ours, peer_name="", peer=None, target="", other=None):
        cells = [label, fmt_s(ours), peer_name, fmt_s(peer) if peer is not None else "",
                 (ratio(peer, ours) + (f" ({target})" if target else "")) if peer is not None else target]
        if other_env is not None:
            cells += [fmt_s(other), ratio(other, ours) if other is not None else ""]
        return cells

    rows = [
        row("python -c pass (the interpreter alone)", bare),
        row('python -c "import sct_sdk"', imp, other=imp_o),
        row("sct --help", help_s, target="<= 0.25 s", other=help_o),
        row(f"sct solve, {N_BLOCKS} blocks (domain verdict remembered)", solve_s, "FD lama-first", fd_s, ">= 1.5x",
            other=solve_o),
        row(f"sct solve, {N_BLOCKS} blocks (cold: tarski checks the domain)", cold_s, "FD lama-first", fd_s2,
            other=cold_o),
        row(f"sct validate, {len(plan40)}-step plan", validate_s, "VAL Validate", val_s, other=validate_o),
    ]
    print_table(f"Start-up: whole processes, median of {args.repeat} paired runs", columns, rows,
                caption=f"FD lama-first median over both pairings: {fmt_s(fd_med)}. Byte code cached; "
                        "SCT_CACHE_DIR in a temporary folder.")
    console.print(f"sct solve {N_BLOCKS} blocks: {fd_s / solve_s:.2f}x faster than FD lama-first (whole process); "
                  f"sct --help {help_s:.3f} s; import sct_sdk {imp:.3f} s; interpreter {bare:.3f} s")


if __name__ == "__main__":
    main()

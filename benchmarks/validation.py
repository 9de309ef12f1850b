"""Plan validation speed: the sct validator vs VAL and unified-planning, per call.

    python benchmarks/validation.py [--quick]

The task is a random 14-block Blocksworld problem whose Fast Downward lama-first plan has
40 steps; the plan is validated as it is, and with steps 21 and 22 swapped (invalid at step 21).
sct is timed warm (``Sct().validate(task, plan)`` on a task already compiled: the RL reward
case), cold (``PlanValidator(task)`` compiled + one validation) and as the ``sct validate``
process; VAL's ``Validate`` runs one process per call; unified-planning's sequential plan
validator runs in-process on its own parsed problem. Ratios are peer time / sct warm time.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from sct_suites import random_blocks
import peers
from harness import fmt_s, print_table, ratio, time_call

from sct_sdk import Plan, Sct

PLAN_LENGTH = 40
N_BLOCKS = 14


def forty_step_problem(workdir: Path) -> tuple[Path, Path, list[str]]:
    """The first seed whose FD lama-first plan has exactly 40 steps (deterministic)."""
    for seed in range(200):
        domain, problem = random_blocks.write_problem(workdir, N_BLOCKS, seed)
        fd = peers.fast_downward_process(domain, problem, 60)
        if fd.ok and len(fd.value) == PLAN_LENGTH:
            return domain, problem, fd.value
    raise SystemExit(f"no seed below 200 gives a {PLAN_LENGTH}-step plan")


def swapped(lines: list[str], at: int) -> list[str]:
    out = list(lines)
    out[at], out[at + 1] = out[at + 1], out[at]
    return out


def sct_process(domain: Path, problem: Path, plan_file: Path) -> bool:
    sct_cli = Path(sys.executable).parent / "sct"
    return subprocess.run([str(sct_cli), "validate", str(domain), str(problem), str(plan_file)],
                          capture_output=True).returncode == 0


def rows_for(sct: Sct, domain: Path, problem: Path, lines: list[str], label: str, args) -> list[list[str]]:
    from sct_validator import PlanValidator

    plan_file = problem.with_name(f"{label}.plan")
    plan_file.write_text("\n".join(lines) + "\n")
    task = sct.load_task(domain, problem)
    plan = Plan.of(line.strip("()").split() for line in lines)
    warm_s, verdict = time_call(lambda: sct.validate(task, plan), args.repeat * 20)
    cold_s, _ = time_call(lambda: PlanValidator(task).validate(plan), args.repeat * 4)
    sct_proc_s, sct_proc_ok = time_call(lambda: sct_process(domain, problem, plan_file), args.repeat)
    val_s, val_ok = time_call(lambda: peers.val_validate(domain, problem, plan_file), args.repeat)
    up_validate = peers.unified_planning_validator(domain, problem, plan_file)
    up_s, up_ok = time_call(up_validate, args.repeat)
    sct_ok = verdict.success
    failure = f", fails at step {verdict.first_failure.index + 1}" if verdict.first_failure else ""
    agree = ("yes" if sct_ok == val_ok == up_ok == sct_proc_ok
             else f"NO (sct {sct_ok}, CLI {sct_proc_ok}, VAL {val_ok}, UP {up_ok})")
    return [
        [f"{label}: sct warm (Sct().validate, compiled task)", fmt_s(warm_s), "1.0x", f"{sct_ok}{failure}", agree],
        [f"{label}: sct cold (compile + validate)", fmt_s(cold_s), ratio(cold_s, warm_s), "", ""],
        [f"{label}: sct validate (CLI process)", fmt_s(sct_proc_s), ratio(sct_proc_s, warm_s), str(sct_proc_ok), ""],
        [f"{label}: VAL Validate (process)", fmt_s(val_s), ratio(val_s, warm_s), str(val_ok), ""],
        [f"{label}: unified-planning validator (in-process)", fmt_s(up_s), ratio(up_s, warm_s), str(up_ok), ""],
    ]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--repeat", type=int, default=10)
    args = parser.parse_args(argv)
    if args.quick:
        args.repeat = 3
    sct = Sct()
    with tempfile.TemporaryDirectory(prefix="bench-validate-") as tmp:
        domain, problem, lines = forty_step_problem(Path(tmp))
        rows = rows_for(sct, domain, problem, lines, "valid", args)
        rows += rows_for(sct, domain, problem, swapped(lines, PLAN_LENGTH // 2), "swapped", args)
    print_table(f"Validating a {PLAN_LENGTH}-step plan ({N_BLOCKS} blocks, {problem.stem}): median per call",
                ["validator", "time", "peer/sct warm", "verdict", "all agree"], rows,
                caption="Target: VAL per call >= 10x the sct per-call time.")


if __name__ == "__main__":
    main()

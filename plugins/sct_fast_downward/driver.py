"""Run the Fast Downward driver as a subprocess in a private working directory."""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from sct_sdk.errors import SctError

INSTALL_HINT = "the 'fast-downward' planner needs the up-fast-downward package: pip install 'sct[fd]'"

#: The satisficing configuration (LAMA's first iteration) and the optimal one (A* with LM-cut).
SATISFICING_ARGS = ("--alias", "lama-first")
OPTIMAL_ARGS = ("--search", "astar(lmcut())")


@dataclass(frozen=True)
class DriverRun:
    """What one driver process left behind."""

    exit_code: int | None  # ``None`` when it was killed at the wall-clock limit
    stdout: str
    stderr: str
    wall_s: float
    plan_text: str | None  # the content of ``sas_plan``, if the driver wrote one

    @property
    def timed_out(self) -> bool:
        return self.exit_code is None


def driver_script() -> Path:
    """The ``fast-downward.py`` driver shipped in the up-fast-downward wheel, found without
    importing the package (its import loads unified-planning: seconds)."""
    spec = importlib.util.find_spec("up_fast_downward")  # the optional fd extra
    if spec is None or spec.origin is None:
        raise SctError(INSTALL_HINT)
    script = Path(spec.origin).parent / "downward" / "fast-downward.py"
    if not script.is_file():
        raise SctError(f"{INSTALL_HINT} (the installed wheel has no driver at {script})")
    return script


def driver_command(optimal: bool, memory_limit_mb: int | None) -> list[str]:
    """The full driver command line for ``domain.pddl`` and ``problem.pddl`` in the cwd."""
    cmd = [sys.executable, str(driver_script())]
    if memory_limit_mb is not None:
        cmd += ["--overall-memory-limit", f"{int(memory_limit_mb)}M"]
    if optimal:
        return cmd + ["domain.pddl", "problem.pddl", *OPTIMAL_ARGS]
    return cmd + [*SATISFICING_ARGS, "domain.pddl", "problem.pddl"]


def run_driver(workdir: Path, domain_pddl: str, problem_pddl: str, *, optimal: bool,
               timeout_s: float | None, memory_limit_mb: int | None) -> DriverRun:
    """Write the PDDL into ``workdir`` and run the driver there (it writes output.sas, sas_plan).

    ``timeout_s`` is a wall-clock limit on the whole process group; past it the driver and
    its translator/search children are killed.
    """
    (workdir / "domain.pddl").write_text(domain_pddl, encoding="utf-8")
    (workdir / "problem.pddl").write_text(problem_pddl, encoding="utf-8")
    cmd = driver_command(optimal, memory_limit_mb)
    start = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout_s)
        exit_code: int | None = proc.returncode
    except subprocess.TimeoutExpired:
        _kill_group(proc.pid)
        stdout, stderr = proc.communicate()
        exit_code = None
    wall_s = time.perf_counter() - start
    plan_file = workdir / "sas_plan"
    plan_text = plan_file.read_text(encoding="utf-8") if plan_file.is_file() else None
    return DriverRun(exit_code, stdout, stderr, wall_s, plan_text)


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:  # it ended between the timeout and the kill
        pass

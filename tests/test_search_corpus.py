"""Coverage on the IPC conformance corpus, against Fast Downward lama-first (reference.json).

Every problem counts: one that does not parse, fails, or yields an invalid plan is a miss.
"""

from __future__ import annotations

import json
import os

import pytest

from sct_sdk import Sct
from sct_sdk.grounding import compile_task
from .conftest import IPC_CORPUS as CORPUS
from . import lifted_reference as ref

#: seconds per problem; the target (DESIGN.md) is measured at 30 s
TIME_LIMIT = float(os.environ.get("SCT_CORPUS_TIME_LIMIT", "30"))
#: at least this share of the problems Fast Downward lama-first solves
REQUIRED_SHARE = 0.9


def _solve_all() -> tuple[int, int, list[str]]:
    sct = Sct()
    reference = json.loads((CORPUS / "reference.json").read_text())
    fd_solved = sum(1 for e in reference if e["fd_status"] == "solved")
    misses, solved = [], 0
    for entry in reference:
        name = entry["problem"]
        try:
            task = sct.load_task(CORPUS / entry["domain"], CORPUS / name)
        except Exception as exc:  # noqa: BLE001 - every failure is a miss, recorded with its cause
            misses.append(f"{name}: does not parse: {type(exc).__name__}")
            continue
        result = sct.solve(task, "gbfs", timeout_s=TIME_LIMIT, memory_limit_mb=4000)
        if not result.solved:
            misses.append(f"{name}: {result.status.value} {result.message}")
            continue
        compiled = compile_task(task)
        simulated = compiled.simulate(result.plan)
        if simulated is None or not compiled.is_goal(simulated[0][-1]) or ref.simulate(task, result.plan) is None:
            misses.append(f"{name}: INVALID plan")
            continue
        solved += 1
    return solved, fd_solved, misses


@pytest.mark.slow
def test_corpus_coverage_against_fast_downward():
    solved, fd_solved, misses = _solve_all()
    assert not [m for m in misses if "INVALID" in m], misses
    assert solved >= REQUIRED_SHARE * fd_solved, f"solved {solved} of {fd_solved} FD solves:\n" + "\n".join(misses)

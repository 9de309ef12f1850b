"""Differential test of the grounder: on every IPC corpus problem ``compile_task`` gives exactly
the compiled task the previous grounder gave (atoms, operators and their order, masks, costs,
init and goal), recorded as digests in ``grounding_digests.json``.

The digests were written by the grounder before the join-based rewrite (issue 13); rerun
``python -m tests.test_grounding_corpus`` to rewrite them after an intended change.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from sct_sdk import Sct
from sct_sdk.grounding import CompiledTask, compile_task

from .conftest import IPC_CORPUS as CORPUS

DIGESTS = Path(__file__).with_name("grounding_digests.json")
RECORDED: dict[str, dict] = json.loads(DIGESTS.read_text())


def digest(c: CompiledTask) -> str:
    """A hash of everything grounding decides."""
    fields = (c.atoms, sorted(c.static_atoms), c.init, c.goal_pos, c.goal_neg, c.goal_reachable, c.pre, c.neg,
              c.add, c.delete, c.cost, c.steps, c.pre_atoms, c.add_atoms, c.required_by, c.unit_cost)
    return hashlib.sha256(repr(fields).encode()).hexdigest()


def _manifest() -> dict[str, str]:
    return {e["problem"]: e["domain"] for e in json.loads((CORPUS / "manifest.json").read_text())}


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


@pytest.mark.parametrize("problem", [
    pytest.param(p, marks=pytest.mark.slow) if entry["slow"] else p for p, entry in sorted(RECORDED.items())])
def test_grounding_matches_the_recorded_grounding(sct, problem):
    task = sct.load_task(CORPUS / _manifest()[problem], CORPUS / problem)
    compiled = compile_task(task)
    assert compiled.n_operators == RECORDED[problem]["operators"]
    assert digest(compiled) == RECORDED[problem]["sha256"]


def test_every_corpus_problem_has_a_digest():
    assert set(_manifest()) == set(RECORDED)


if __name__ == "__main__":  # rewrite the digests (after an intended change to grounding)
    import time

    sct = Sct()
    out = {}
    for problem, domain in sorted(_manifest().items()):
        started = time.perf_counter()
        compiled = compile_task(sct.load_task(CORPUS / domain, CORPUS / problem))
        out[problem] = {"sha256": digest(compiled), "operators": compiled.n_operators,
                        "slow": time.perf_counter() - started > 0.2}
    DIGESTS.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")

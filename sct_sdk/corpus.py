"""Run a planner and a validator over a benchmark corpus (manifest + reference results)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Iterator

from .errors import SctError
from .host import Sct
from .resultlog import ResultLog


@dataclass(frozen=True)
class CorpusEntry:
    """One problem of a corpus, with the reference planner's result when known."""

    id: str
    domain_name: str
    domain_file: Path
    problem_file: Path
    reference: dict[str, Any]


def read_corpus(root: str | Path) -> list[CorpusEntry]:
    """Entries of ``root/manifest.json``, joined with ``root/reference.json`` when present."""
    root = Path(root)
    try:
        manifest = json.loads((root / "manifest.json").read_text())
    except (OSError, ValueError) as exc:
        raise SctError(f"{root / 'manifest.json'}: cannot read corpus manifest: {exc}") from None
    reference = {}
    if (root / "reference.json").exists():
        reference = {r["problem"]: r for r in json.loads((root / "reference.json").read_text())}
    return [
        CorpusEntry(e["problem"], e["domain_name"], root / e["domain"], root / e["problem"], reference.get(e["problem"], {}))
        for e in manifest
    ]


def check_entry(sct: Sct, entry: CorpusEntry, planner: str, timeout_s: float, validator: str) -> dict[str, Any]:
    """Solve one corpus problem and validate the plan; the record ``run_corpus`` logs."""
    record: dict[str, Any] = {"id": entry.id, "domain": entry.domain_name, "planner": planner}
    try:
        task = sct.load_task(entry.domain_file, entry.problem_file)
    except SctError as exc:
        return {**record, "status": "parse-error", "message": str(exc)}
    result = sct.solve(task, planner=planner, timeout_s=timeout_s)
    record.update(status=result.status.value, time_s=round(result.time_s, 4), expanded=result.expanded)
    if result.plan is not None:
        verdict = sct.validate(task, result.plan, validator=validator)
        record.update(length=len(result.plan), cost=result.cost, valid=verdict.success)
    record["reference_status"] = entry.reference.get("fd_status")
    record["reference_length"] = entry.reference.get("length")
    return record


def run_corpus(
    sct: Sct,
    root: str | Path,
    log_path: str | Path,
    *,
    planner: str = "gbfs",
    timeout_s: float = 30.0,
    validator: str = "sct",
    on_record: Callable[[dict[str, Any]], None] | None = None,
) -> Iterator[dict[str, Any]]:
    """Check every corpus problem not yet in the log at ``log_path``; yields all records."""
    log = ResultLog(log_path)
    for entry in read_corpus(root):
        if entry.id not in log:
            log.append(check_entry(sct, entry, planner, timeout_s, validator))
        record = log.records[entry.id]
        if on_record:
            on_record(record)
        yield record


def summarise(records: list[dict[str, Any]]) -> dict[str, Any]:
    """Coverage per domain and overall, against the reference planner."""
    domains: dict[str, dict[str, int]] = {}
    for r in records:
        d = domains.setdefault(r["domain"], {"problems": 0, "solved": 0, "valid": 0, "reference_solved": 0})
        d["problems"] += 1
        d["solved"] += r["status"] == "solved"
        d["valid"] += bool(r.get("valid"))
        d["reference_solved"] += r.get("reference_status") == "solved"
    solved = sum(d["solved"] for d in domains.values())
    reference = sum(d["reference_solved"] for d in domains.values())
    return {
        "problems": len(records),
        "solved": solved,
        "valid": sum(d["valid"] for d in domains.values()),
        "reference_solved": reference,
        "coverage_ratio": solved / reference if reference else None,
        "domains": domains,
    }

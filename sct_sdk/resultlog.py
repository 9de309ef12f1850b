"""Append-only JSONL result logs that survive a crash: long jobs resume from them.

Each record has a unique ``id``.  Records are flushed and fsynced one by one; a last line
cut short by a crash is dropped (and rewritten when that work unit runs again), so a
resumed job ends with every record exactly once.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Iterable, Iterator


class ResultLog:
    """The records of one job, keyed by ``id``, backed by a JSONL file."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.records: dict[str, dict[str, Any]] = {}
        if self.path.exists():
            self._load()

    def _load(self) -> None:
        raw = self.path.read_bytes()
        good = 0
        for line in raw.splitlines(keepends=True):
            if not line.endswith(b"\n"):
                break  # a record cut short by a crash
            try:
                record = json.loads(line)
            except ValueError:
                break
            self.records[str(record["id"])] = record
            good += len(line)
        if good != len(raw):
            with open(self.path, "r+b") as f:
                f.truncate(good)

    def __contains__(self, record_id: object) -> bool:
        return str(record_id) in self.records

    def __len__(self) -> int:
        return len(self.records)

    def __iter__(self) -> Iterator[dict[str, Any]]:
        return iter(self.records.values())

    def append(self, record: dict[str, Any]) -> None:
        """Write one record durably; a record whose ``id`` is already logged is refused."""
        key = str(record["id"])
        if key in self.records:
            raise ValueError(f"record {key!r} is already in {self.path}")
        self._write([record])

    def extend(self, records: Iterable[dict[str, Any]]) -> None:
        """Write a work unit's records with one write and one fsync.

        Records whose ``id`` is already logged are skipped, so a work unit that ran twice
        (once before a crash, once after) leaves each record once.
        """
        new: dict[str, dict[str, Any]] = {}
        for record in records:
            key = str(record["id"])
            if key not in self.records:
                new.setdefault(key, record)
        if new:
            self._write(list(new.values()))

    def _write(self, records: list[dict[str, Any]]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with open(self.path, "a", encoding="utf-8") as f:
            f.write("".join(json.dumps(r, sort_keys=True) + "\n" for r in records))
            f.flush()
            os.fsync(f.fileno())
        for record in records:
            self.records[str(record["id"])] = record

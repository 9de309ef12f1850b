"""Append-only JSONL result logs that survive a crash: long jobs resume from them.

Each record has a unique ``id``.  Every write is flushed to the operating system, so a
killed or crashed process loses nothing it logged; writes are fsynced at most once per
``sync_interval`` seconds (default 1 s), so a power cut loses at most the last second.  A
last line cut short is dropped (and rewritten when that work unit runs again), so a resumed
job ends with every record exactly once.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Iterable, Iterator


class ResultLog:
    """The records of one job, keyed by ``id``, backed by a JSONL file."""

    def __init__(self, path: str | Path, sync_interval: float = 1.0):
        self.path = Path(path)
        self.records: dict[str, dict[str, Any]] = {}
        self.sync_interval = sync_interval
        self._synced_at = float("-inf")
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
        """Write a work unit's records with one write.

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
            if time.monotonic() - self._synced_at >= self.sync_interval:
                os.fsync(f.fileno())
                self._synced_at = time.monotonic()
        for record in records:
            self.records[str(record["id"])] = record

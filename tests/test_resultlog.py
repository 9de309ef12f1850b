"""ResultLog: records survive a crash exactly once."""

from __future__ import annotations

import json

import pytest

from sct_sdk.resultlog import ResultLog


def test_records_are_reloaded_after_restart(tmp_path):
    path = tmp_path / "log.jsonl"
    log = ResultLog(path)
    log.append({"id": "a", "x": 1})
    log.append({"id": "b", "x": 2})
    again = ResultLog(path)
    assert [r["id"] for r in again] == ["a", "b"]
    assert "a" in again and "c" not in again


def test_a_record_cut_short_by_a_crash_is_dropped_and_rewritten(tmp_path):
    path = tmp_path / "log.jsonl"
    path.write_text(json.dumps({"id": "a"}) + "\n" + '{"id": "b", "x"')
    log = ResultLog(path)
    assert len(log) == 1
    log.append({"id": "b", "x": 2})
    lines = path.read_text().splitlines()
    assert [json.loads(line)["id"] for line in lines] == ["a", "b"]


def test_duplicate_ids_are_refused(tmp_path):
    log = ResultLog(tmp_path / "log.jsonl")
    log.append({"id": 1})
    with pytest.raises(ValueError, match="already"):
        log.append({"id": "1"})


def test_extend_writes_a_batch_once_and_skips_logged_ids(tmp_path):
    path = tmp_path / "log.jsonl"
    log = ResultLog(path)
    log.append({"id": "a", "x": 1})
    log.extend([{"id": "a", "x": 9}, {"id": "b", "x": 2}, {"id": "b", "x": 3}, {"id": "c", "x": 4}])
    again = ResultLog(path)
    assert [(r["id"], r["x"]) for r in again] == [("a", 1), ("b", 2), ("c", 4)]
    assert len(path.read_text().splitlines()) == 3


def test_writes_are_flushed_at_once_and_fsynced_at_most_once_per_interval(tmp_path, monkeypatch):
    import os

    synced = []
    monkeypatch.setattr(os, "fsync", lambda fd: synced.append(fd))
    path = tmp_path / "log.jsonl"
    log = ResultLog(path, sync_interval=3600)
    for i in range(5):
        log.append({"id": i})
        assert len(path.read_text().splitlines()) == i + 1  # flushed: another process sees it now
    assert len(synced) == 1  # the first write only, within the hour
    eager = ResultLog(tmp_path / "eager.jsonl", sync_interval=0)
    for i in range(3):
        eager.append({"id": i})
    assert len(synced) == 4

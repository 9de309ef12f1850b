"""``sct eval --suite DIR`` on a ``sct data build`` folder: its held-out split, one suite per entry."""

import json

import pytest

from sct_eval import load_tasks
from sct_eval.sources import HELD_OUT
from sct_sdk.errors import SctError


def test_held_out_rows_become_tasks(sct, plan_data):
    rows = [json.loads(line) for line in (plan_data / HELD_OUT).read_text().splitlines()]
    tasks = load_tasks(sct, str(plan_data))
    assert [t.id for t in tasks] == [r["id"] for r in rows] and len(tasks) == 4
    assert {t.suite for t in tasks} == {"blocksworld"}
    assert [t.index for t in tasks] == [0, 1, 2, 3]
    for task, row in zip(tasks, rows):
        assert task.optimal_length == row["optimal_length"] and task.bucket == row["bucket"]
        plan = sct.parse_plan(row["plan"])
        assert sct.validate(task.task, plan).success  # the row's certified plan solves the task
    assert len(load_tasks(sct, str(plan_data), n=2)) == 2


def test_folder_without_suite_or_held_out_split_is_refused(sct, tmp_path):
    with pytest.raises(SctError, match=r"no such suite folder \(it needs a suite.jsonl, or the held_out.jsonl"):
        load_tasks(sct, str(tmp_path))


def test_broken_held_out_row_is_located(sct, tmp_path):
    (tmp_path / HELD_OUT).write_text('{"id": "x", "suite": "s", "domain": "blocksworld"}\n')
    with pytest.raises(SctError, match=r"held_out.jsonl:1: the row lacks the field 'problem_pddl'"):
        load_tasks(sct, str(tmp_path))

"""ProgressLines: rich bars on a terminal; throttled, flushed plain lines in a log."""

from __future__ import annotations

import io
import re

import pytest
from click.testing import CliRunner
from rich.console import Console

from sct_cli.main import cli
from sct_sdk.errors import SctError
from sct_sdk.progress_lines import ProgressLines, duration, progress_interval


class Clock:
    """A fake monotonic clock the test moves by hand."""

    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def plain(interval: float | None = 5.0) -> tuple[ProgressLines, io.StringIO, Clock]:
    out, clock = io.StringIO(), Clock()
    return ProgressLines(Console(file=out, force_terminal=False), interval=interval, clock=clock), out, clock


def lines_of(out: io.StringIO) -> list[str]:
    text = out.getvalue()
    assert text.endswith("\n") and "\n\n" not in text, "no blank lines"
    return text.splitlines()


def test_lines_are_throttled_per_task_and_start_and_finish_always_show():
    lines, out, clock = plain(interval=5)
    with lines:
        lines.start("drawing problems", 12)
        for done in range(1, 13):
            clock.now += 1
            lines.update("drawing problems", done)
    assert lines_of(out) == [
        "[00:00:00] drawing problems: started  0/12",
        "[00:00:05] drawing problems  5/12  elapsed 5s  eta 7s",
        "[00:00:10] drawing problems  10/12  elapsed 10s  eta 2s",
        "[00:00:12] drawing problems  12/12  elapsed 12s",
        "[00:00:12] drawing problems: done",
    ]


def test_a_line_carries_stage_step_total_info_elapsed_and_eta():
    lines, out, clock = plain(interval=5)
    with lines:
        lines.start("train:1-SFT", unit="step")
        lines.update("train:1-SFT", 0, 900, "loss 2.1")
        clock.now += 83
        lines.update("train:1-SFT", 120, 900, "loss 0.412")
        clock.now += 1
        lines.update("train:1-SFT", 120, 900, "")
        lines.finish("train:1-SFT")
    assert lines_of(out) == [
        "[00:00:00] train:1-SFT: started",
        "[00:01:23] train:1-SFT  step 120/900  loss 0.412  elapsed 1m23s  eta 8m59s",
        "[00:01:24] train:1-SFT: done",
    ]


def test_each_task_has_its_own_interval_and_an_unknown_total_has_no_eta():
    lines, out, clock = plain(interval=5)
    with lines:
        lines.start("a")
        clock.now += 3
        lines.start("b", unit="step")
        clock.now += 3
        lines.update("a", 7)
        lines.update("b", 2, info="reward 0.5")
        clock.now += 3
        lines.update("b", 4, info="reward 0.75")
    assert lines_of(out) == [
        "[00:00:00] a: started",
        "[00:00:03] b: started",
        "[00:00:06] a  7  elapsed 6s",
        "[00:00:09] b  step 4  reward 0.75  elapsed 6s",
        "[00:00:09] a: done",
        "[00:00:09] b: done",
    ]


def test_interval_zero_prints_every_update():
    lines, out, clock = plain(interval=0)
    with lines:
        for done in range(1, 4):
            clock.now += 0.1
            lines.update("eval", done, 3)
    assert lines_of(out) == ["[00:00:00] eval: started  0/3", "[00:00:00] eval  1/3  elapsed 0s",
                             "[00:00:00] eval  2/3  elapsed 0s  eta 0s", "[00:00:00] eval  3/3  elapsed 0s",
                             "[00:00:00] eval: done"]


def test_a_task_starts_at_its_first_update_and_an_error_adds_no_line():
    lines, out, clock = plain()
    with pytest.raises(SctError), lines:
        raise SctError("bad input")
    assert out.getvalue() == ""
    lines, out, clock = plain()
    with pytest.raises(SctError), lines:
        clock.now += 2
        lines.update("building x", 1, 4)
        raise SctError("bad plan")
    assert lines_of(out) == ["[00:00:02] building x: started  0/4"]


def test_notes_and_messages_of_stages_never_started_are_time_stamped():
    lines, out, clock = plain()
    with lines:
        lines.finish("data", "done before (resumed)")
        clock.now += 65
        lines.note("report: writing the report")
    assert lines_of(out) == ["[00:00:00] data: done before (resumed)", "[00:01:05] report: writing the report"]


def test_a_terminal_gets_rich_bars_and_the_stage_lines():
    out = io.StringIO()
    lines = ProgressLines(Console(file=out, force_terminal=True, force_interactive=True), info=True)
    assert lines.bars is not None
    with lines:
        lines.start("eval")
        lines.update("eval", 1, 2, "loss 1")
        lines.finish("eval")
    assert "eval: done" in out.getvalue() and not re.search(r"\[\d\d:\d\d:\d\d\]", out.getvalue())


def test_the_interval_comes_from_the_environment(monkeypatch):
    monkeypatch.delenv("SCT_PROGRESS_INTERVAL", raising=False)
    assert progress_interval() == 5
    monkeypatch.setenv("SCT_PROGRESS_INTERVAL", "0")
    assert progress_interval() == 0 and plain(interval=None)[0].interval == 0
    for bad in ("soon", "-1", "nan"):
        monkeypatch.setenv("SCT_PROGRESS_INTERVAL", bad)
        with pytest.raises(SctError, match="SCT_PROGRESS_INTERVAL"):
            progress_interval()


def test_durations():
    assert [duration(s) for s in (0, 45.9, 83, 470, 7509)] == ["0s", "45s", "1m23s", "7m50s", "2h05m09s"]


def test_suite_build_writes_plain_progress_lines_to_a_log(tmp_path):
    result = CliRunner().invoke(cli, ["suite", "build", "machine-parts-assembly", "--n", "3", "--no-plot",
                                      "--out", str(tmp_path / "mpa")], env={"SCT_PROGRESS_INTERVAL": "0"})
    assert result.exit_code == 0, result.stderr
    stamped = [line for line in result.stderr.splitlines() if re.match(r"\[\d\d:\d\d:\d\d\] ", line)]
    assert [line[11:].split("  elapsed")[0] for line in stamped] == [
        "building machine-parts-assembly: started  0/3", *(f"building machine-parts-assembly  {d}/3" for d in (1, 2, 3)),
        "building machine-parts-assembly: done"]
    assert result.stderr.startswith(stamped[0]) and "\n\n" not in result.stderr
    assert "machine-parts-assembly: 3 tasks" in result.stderr

"""Fuzzing the plan and state readers: garbage of any size is read, or refused with a short
message, in linear time; the fast paths agree with the exact readers they stand in for."""

from __future__ import annotations

import time

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from sct_pddl import plan_formats, read_plan, read_plan_ipc, read_plan_list, read_state_list
from sct_sdk.errors import PlanFormatError
from sct_sdk.listformat import FINAL_PATTERN, extract_final

from .test_plan_formats import TASK

READERS = {"auto": read_plan, "ipc": read_plan_ipc, "list": read_plan_list, "state": read_state_list}
#: pieces that make garbage look like every format at once
PIECES = ["[", "]", ",", " ", "\n", "'", '"', "(", ")", ";", ":", "<FINAL>", "</FINAL>", "\ufeff",
          "unstack", "stack", "top", "3", "7", "0", "03", "b4", "r0", "'b3'", '"7"', "''", "[[stack, 3, 4, 0]]",
          "(unstack b3 b7 r0)", "1: ", "[1]", "x" * 200]
GARBAGE = st.lists(st.sampled_from(PIECES), min_size=1, max_size=40).map("".join)
FUZZ = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
#: seconds allowed per MB: ~10x what the readers take on a loaded CI machine, a fraction of a
#: second of a quadratic reader's (1 MB took minutes before the readers were made linear)
SECONDS_PER_MB = 5.0
MESSAGE_LIMIT = 200  # a line number, what is wrong, and a quote of at most 80 characters


def read_or_refuse(reader, text: str) -> str | None:
    """The error message, or ``None`` when ``text`` was read."""
    try:
        for task in (None, TASK):
            reader(text, task)
    except PlanFormatError as exc:
        return str(exc)
    return None


def scan_only(text: str, what: str):
    """The exact token-by-token reader alone, without the fast path."""
    first = plan_formats._SPACE.match(text).end()
    if not text.startswith("[", first):
        return plan_formats._read_lists(text, what)  # the same check raises
    return plan_formats._scan(text, first + 1, what)


def outcome(read, *args):
    try:
        return read(*args)
    except PlanFormatError as exc:
        return str(exc)


@FUZZ
@given(text=GARBAGE)
def test_the_fast_list_path_agrees_with_the_token_scanner(text):
    for candidate in (text, "[" + text + "]", "[[" + text + "]]"):
        assert outcome(plan_formats._read_lists, candidate, "action") == outcome(scan_only, candidate, "action")


@FUZZ
@given(text=GARBAGE)
def test_extract_final_is_the_last_match_of_the_papers_pattern(text):
    matches = FINAL_PATTERN.findall(text)
    assert extract_final(text) == (matches[-1] if matches else None)


@FUZZ
@given(text=GARBAGE)
def test_garbage_is_read_or_refused_with_a_short_message_and_a_line(text):
    for reader in READERS.values():
        message = read_or_refuse(reader, text)
        assert message is None or (message.startswith("line ") and len(message) < MESSAGE_LIMIT), message


def timed(reader, text: str) -> tuple[float, str | None]:
    """CPU seconds (other processes on the machine do not count) and the error message."""
    start = time.process_time()
    message = read_or_refuse(reader, text)
    return time.process_time() - start, message


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(unit=GARBAGE, reader=st.sampled_from(sorted(READERS)))
def test_a_megabyte_of_garbage_takes_linear_time(unit, reader):
    text = unit * (1_000_000 // len(unit) + 1)
    seconds, message = timed(READERS[reader], text)
    assert seconds < SECONDS_PER_MB * len(text) / 1e6, f"{reader}: {seconds:.1f}s for {len(text)} characters"
    assert message is None or len(message) < MESSAGE_LIMIT


def valid_plans(size: int) -> dict[str, str]:
    step_list, step_ipc = "[unstack, 3, 7, 0], [stack, 3, 4, 0], ", "(unstack b3 b7 r0)\n(stack b3 b4 r0)\n"
    as_list = "[" + step_list * (size // len(step_list)) + "]"
    return {"list": as_list, "ipc": step_ipc * (size // len(step_ipc)), "auto": f"thinking\n<FINAL>{as_list}</FINAL>",
            "state": "[" + "[on-table, 7, 1], [top, 3], " * (size // 28) + "]"}


@pytest.mark.parametrize("reader", sorted(READERS))
def test_a_megabyte_in_each_format_takes_linear_time(reader):
    text = valid_plans(1_000_000)[reader]
    seconds, message = timed(READERS[reader], text)  # read twice: without and with the task
    assert message is None
    assert seconds < 2 * SECONDS_PER_MB, f"{reader}: {seconds:.1f}s"


@pytest.mark.parametrize("text", ["[" * 100_000, "[[" + "a, " * 300_000 + "[", "(a" + " " * 1_000_000 + "x",
                                  "[[a]" + "\n" * 1_000_000 + "b", "<FINAL>" * 150_000, '[["' + "a" * 1_000_000])
def test_pathological_inputs_take_linear_time_and_count_lines_once(text, monkeypatch):
    counted = []
    line_of = plan_formats._line_of
    monkeypatch.setattr(plan_formats, "_line_of", lambda text, pos: counted.append(pos) or line_of(text, pos))
    for reader in READERS.values():
        seconds, message = timed(reader, text)
        assert seconds < SECONDS_PER_MB * max(1.0, len(text) / 1e6)
        assert message is not None and len(message) < MESSAGE_LIMIT
    assert len(counted) <= 2 * 2 * len(READERS)  # a line number is counted for an error only (two tasks per reader)

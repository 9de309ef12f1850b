"""One progress channel: work reports through its ``Sct``'s events; listeners draw or collect them."""

from __future__ import annotations

import io

from rich.console import Console

from sct_sdk import Sct, create_plugin_manager, hookimpl
from sct_sdk.events import Event
from sct_sdk.progress import show_progress


class Collector:
    def __init__(self) -> None:
        self.events: list[Event] = []

    @hookimpl
    def sct_on_event(self, event: Event) -> None:
        self.events.append(event)


def isolated(*plugins: object) -> Sct:
    return Sct(create_plugin_manager(load_entrypoints=False, plugins=list(plugins)))


def test_a_progress_task_sends_start_advance_note_and_finish_events():
    collector = Collector()
    task = isolated(collector).progress("data", 10, unit="examples", info="keys")
    task.update(4, info="drawing")
    task.update(10, 12)
    task.note("3 rerolled")
    task.finish("built")
    assert [(e.kind, e.stage, e.message, e.current, e.total, e.data) for e in collector.events] == [
        ("start", "data", "keys", None, 10, {"unit": "examples"}),
        ("advance", "data", "drawing", 4, 10, {}),
        ("advance", "data", "", 10, 12, {}),
        ("note", "data", "3 rerolled", None, None, {}),
        ("finish", "data", "built", None, None, {}),
    ]


def test_show_progress_draws_the_events_as_plain_lines_and_then_stops_listening(monkeypatch):
    monkeypatch.setenv("SCT_PROGRESS_INTERVAL", "0")
    out, sct = io.StringIO(), isolated()
    with show_progress(sct, Console(file=out, force_terminal=False), info=True):
        task = sct.progress("train:1-sft", unit="step")
        task.update(5, 10, info="loss 0.5")
        task.note("checkpoint saved")
        task.finish()
    sct.progress("after", 3).update(1)  # no listener any more: nothing printed
    lines = [line.split(" ", 1)[1] for line in out.getvalue().splitlines()]
    assert lines == ["train:1-sft: started", "train:1-sft  step 5/10  loss 0.5  elapsed 0s",
                     "train:1-sft: checkpoint saved", "train:1-sft: done"]
    assert not [p for p in sct.pm.get_plugins() if type(p).__name__ == "ProgressListener"]


def test_two_instances_keep_their_events_apart():
    first, second = Collector(), Collector()
    isolated(first).progress("eval", 2).update(1)
    isolated(second)
    assert [e.kind for e in first.events] == ["start", "advance"] and second.events == []

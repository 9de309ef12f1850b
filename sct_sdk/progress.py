"""Progress of long work, reported through events: one channel for every stage.

Library code reports through the ``Sct`` it works for::

    task = sct.progress("data", total=6316, unit="examples")
    for done in ...:
        task.update(done, info="keys")
    task.finish()

Each call is an :class:`~sct_sdk.events.Event` delivered to every ``sct_on_event``
implementation of that instance.  The CLI listens with :func:`show_progress` (rich bars on a
terminal, plain time-stamped lines otherwise); embedding code registers its own listener.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterator

from .hookspecs import hookimpl

if TYPE_CHECKING:
    from rich.console import Console

    from .events import Event
    from .host import Sct
    from .progress_lines import ProgressLines


@dataclass
class ProgressTask:
    """One named piece of work (``"train:1-sft"``, ``"eval"``) reporting on ``sct``'s events.

    Events: ``start`` when made (``total``, ``data["unit"]``, ``message`` = info), ``advance``
    on :meth:`update` (``current``, ``total``, ``message`` = info), ``finish`` on :meth:`finish`
    (``message``), ``note`` on :meth:`note`.
    """

    sct: "Sct"
    name: str
    total: int | None = None

    def update(self, done: int, total: int | None = None, info: str = "") -> None:
        """``done`` of ``total`` (default: the total given at the start) are done."""
        self.total = total or self.total
        self.sct.emit("advance", self.name, info, current=done, total=self.total)

    def finish(self, message: str = "done") -> None:
        self.sct.emit("finish", self.name, message)

    def note(self, text: str) -> None:
        """A line of news about this work (printed above the bars, or in the log)."""
        self.sct.emit("note", self.name, text)


class ProgressListener:
    """An ``sct_on_event`` plugin that draws every progress event on a :class:`ProgressLines`."""

    def __init__(self, lines: "ProgressLines") -> None:
        self.lines = lines

    @hookimpl
    def sct_on_event(self, event: "Event") -> None:
        lines = self.lines
        if event.kind == "start":
            lines.start(event.stage, event.total, unit=event.data.get("unit", ""), info=event.message)
        elif event.kind == "advance":
            lines.update(event.stage, event.current or 0, event.total, event.message or None)
        elif event.kind == "finish":
            lines.finish(event.stage, event.message or "done")
        elif event.kind == "note":
            lines.note(f"{event.stage}: {event.message}" if event.stage else event.message)


@contextmanager
def show_progress(sct: "Sct", console: "Console", *, info: bool = False) -> Iterator["ProgressLines"]:
    """Draw the progress events of ``sct`` on ``console`` while the block runs (the CLI's one
    listener): rich bars on a terminal, plain lines every few seconds anywhere else."""
    from .progress_lines import ProgressLines

    with ProgressLines(console, info=info) as lines:
        listener = ProgressListener(lines)
        sct.pm.register(listener, name=f"sct-progress-{id(listener)}")
        try:
            yield lines
        finally:
            sct.pm.unregister(listener)

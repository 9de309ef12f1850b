"""Progress and report events: stages emit them, plugins (the CLI's progress bars) receive them."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Event:
    """One thing that happened in a stage.

    ``kind`` is ``"start"``, ``"advance"``, ``"finish"``, ``"note"`` (a line of news) or
    ``"report"``; ``stage`` names the work (``"eval"``, ``"train:1-sft"``); ``current`` and
    ``total`` describe progress; ``message`` is a progress event's info text (e.g. the loss);
    ``data`` carries a report's figures (and a start event's ``unit``).  See
    ``sct_sdk.progress``.
    """

    kind: str
    stage: str
    message: str = ""
    current: int | None = None
    total: int | None = None
    data: dict[str, Any] = field(default_factory=dict)

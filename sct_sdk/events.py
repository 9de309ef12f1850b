"""Progress and report events: stages emit them, plugins (the CLI's progress bars) receive them."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass(frozen=True)
class Event:
    """One thing that happened in a stage.

    ``kind`` is ``"start"``, ``"advance"``, ``"finish"`` or ``"report"``; ``current`` and
    ``total`` describe progress; ``data`` carries a report's figures.
    """

    kind: str
    stage: str
    message: str = ""
    current: int | None = None
    total: int | None = None
    data: dict[str, Any] = field(default_factory=dict)

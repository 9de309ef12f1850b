"""What the loopback peer is told (``PeerConfig``) and what it records (``CommandLog``, JSON lines)."""

from __future__ import annotations

import json
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class PeerConfig:
    """A loopback UR5e: its address (ur-rtde's interfaces take no port, so each peer has its own
    127.0.0.N), where its TCP starts (tool down; default: the default scene's home), and its
    faults: ``drop_after_packages`` (close every connection and stop listening after that many
    RTDE data packages sent), ``drop_after_motions`` (drop when a motion command arrives after
    that many), ``arrive=False`` (the simulated program never
    reaches a target), ``grip_detects=False`` (the gripper closes on nothing).  ``time_scale``
    runs the simulated motion that many times faster than real time; ``log`` is the JSON-lines
    file of every command it receives."""

    host: str = "127.0.0.5"
    port: int = 30004
    gripper_port: int = 63352
    controller_version: tuple[int, int, int, int] = (5, 15, 0, 0)
    xyz: tuple[float, float, float] = (0.3, 0.0, 0.35)
    drop_after_packages: int | None = None
    drop_after_motions: int | None = None
    arrive: bool = True
    grip_detects: bool = True
    time_scale: float = 1.0
    log: str | None = None


class CommandLog:
    """Appends one JSON object a line (``kind`` and fields, ``t`` seconds since the start)."""

    def __init__(self, path: str | None):
        self._path, self._lock, self._start = path, threading.Lock(), time.monotonic()
        if path:
            Path(path).write_text("", encoding="utf-8")

    def add(self, kind: str, **fields: Any) -> None:
        """Record one event."""
        if not self._path:
            return
        line = json.dumps({"t": round(time.monotonic() - self._start, 4), "kind": kind, **fields})
        with self._lock, open(self._path, "a", encoding="utf-8") as out:
            out.write(line + "\n")


def read_log(path: str | Path) -> list[dict[str, Any]]:
    """The events a peer recorded in ``path``."""
    text = Path(path).read_text(encoding="utf-8") if Path(path).exists() else ""
    return [json.loads(line) for line in text.splitlines() if line.strip()]

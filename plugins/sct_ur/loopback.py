"""``LoopbackPeer``: the loopback UR5e (``rtde_peer``) in a child process, with its log."""

from __future__ import annotations

import multiprocessing
import tempfile
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Self

from sct_sdk.errors import SctError

from .kinematics import joints_for
from .peer_config import PeerConfig, read_log

#: seconds the child may take to start listening
START_S = 20.0


class LoopbackPeer:
    """A loopback UR5e of ``config`` in a child process, for as long as the ``with`` block (or
    until ``stop``).  ``events(kind)`` are the commands it received, read from its log."""

    def __init__(self, config: PeerConfig | None = None, **options: Any):
        config = replace(config or PeerConfig(), **options)
        if joints_for(config.xyz) is None:
            raise SctError(f"the loopback UR5e cannot start at {list(config.xyz)}: no tool-down joint solution")
        self._folder = tempfile.TemporaryDirectory(prefix="sct-ur-peer-")
        self.config = replace(config, log=config.log or str(Path(self._folder.name) / "peer.jsonl"))
        self._process: Any = None

    @property
    def host(self) -> str:
        """The peer's address."""
        return self.config.host

    def start(self) -> LoopbackPeer:
        """Start the child and wait until it listens."""
        from .rtde_peer import serve

        context = multiprocessing.get_context("spawn")
        ready = context.Event()
        self._process = context.Process(target=serve, args=(self.config, ready), daemon=True)
        self._process.start()
        deadline = time.monotonic() + START_S
        while not ready.wait(0.05) and self._process.is_alive() and time.monotonic() < deadline:
            pass
        if not ready.is_set() or not self._process.is_alive():
            self.stop()
            raise SctError(f"the loopback UR5e did not start on {self.host} (is the address in use?)")
        return self

    def stop(self) -> None:
        """End the child."""
        if self._process is not None:
            self._process.terminate()
            self._process.join(5)
            self._process = None

    def events(self, kind: str | None = None) -> list[dict[str, Any]]:
        """What the peer recorded (only events of ``kind`` where given)."""
        return [e for e in read_log(self.config.log or "") if kind is None or e["kind"] == kind]

    def __enter__(self) -> Self:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
        self._folder.cleanup()

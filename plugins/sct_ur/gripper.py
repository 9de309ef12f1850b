"""A Robotiq gripper (2F-85 / 2F-140 / Hand-E) through the Robotiq URCap's socket on the arm,
port 63352: ``SET``/``GET`` of the gripper's registers (ACT, GTO, POS, SPE, FOR; STA, OBJ)."""

from __future__ import annotations

import socket
import time
from typing import Self

from .errors import ConnectionLost, GripperError

PORT = 63352
#: POS values: fully open, fully closed
OPEN, CLOSED = 0, 255
#: OBJ values: moving, stopped on an object while opening / closing, at the requested position
MOVING, OBJECT_OPENING, OBJECT_CLOSING, AT_POSITION = 0, 1, 2, 3
#: STA when activation is complete
ACTIVE = 3
#: seconds between polls
POLL_S = 0.02


class RobotiqGripper:
    """One connection to the gripper at ``host``; ``timeout_s`` bounds each reply, activation
    and move.  Use as a context manager, or call ``close()``."""

    def __init__(self, host: str, port: int = PORT, *, timeout_s: float = 5.0, speed: int = 255, force: int = 100):
        self.host, self.port, self.timeout_s, self.speed, self.force = host, port, timeout_s, speed, force
        try:
            self._sock = socket.create_connection((host, port), timeout=timeout_s)
        except OSError as exc:
            raise ConnectionLost(f"cannot reach the Robotiq gripper at {host}:{port}: {exc}") from None
        self._buffer = b""

    def command(self, line: str) -> str:
        """Send one command line, return the reply line."""
        try:
            self._sock.sendall(line.encode() + b"\n")
            while b"\n" not in self._buffer:
                chunk = self._sock.recv(1024)
                if not chunk:
                    raise OSError("the gripper closed the connection")
                self._buffer += chunk
        except OSError as exc:
            raise ConnectionLost(f"lost the Robotiq gripper at {self.host}:{self.port} ({line!r}): {exc}") from None
        reply, self._buffer = self._buffer.split(b"\n", 1)
        return reply.decode(errors="replace").strip()

    def get(self, name: str) -> int:
        """The value of register ``name``."""
        reply = self.command(f"GET {name}")
        word, _, value = reply.partition(" ")
        if word != name or not value.strip().isdigit():
            raise GripperError(f"the gripper answered {reply!r} to GET {name}")
        return int(value)

    def set(self, **values: int) -> None:
        """Set registers (``set(POS=255, GTO=1)``)."""
        line = "SET " + " ".join(f"{name} {int(value)}" for name, value in values.items())
        reply = self.command(line)
        if reply != "ack":
            raise GripperError(f"the gripper answered {reply!r} to {line}")

    def activate(self) -> None:
        """Activate the gripper (if it is not), and wait for the activation to finish."""
        if self.get("STA") == ACTIVE:
            return
        self.set(ACT=1)
        self._wait(lambda: self.get("STA") == ACTIVE, "activate")
        self.set(GTO=1, SPE=self.speed, FOR=self.force)

    def move(self, position: int) -> int:
        """Go to ``position`` (0 open .. 255 closed); the object status when the fingers stop."""
        position = max(OPEN, min(CLOSED, position))
        self.set(POS=position, GTO=1)
        status = MOVING

        def stopped() -> bool:
            nonlocal status
            status = self.get("OBJ")
            return status != MOVING

        # the request is echoed in PRE once the gripper took it; OBJ before that is the last move's
        self._wait(lambda: self.get("PRE") == position, f"take the move to {position}")
        self._wait(stopped, f"move to {position}")
        return status

    def grip(self) -> None:
        """Close on an object; a ``GripperError`` where the fingers close on nothing."""
        if self.move(CLOSED) != OBJECT_CLOSING:
            raise GripperError("the gripper closed on nothing (no object between the fingers)")

    def release(self) -> None:
        """Open fully."""
        self.move(OPEN)

    def position(self) -> int:
        """The fingers' position now (0 open .. 255 closed)."""
        return self.get("POS")

    def _wait(self, done, what: str) -> None:
        deadline = time.monotonic() + self.timeout_s
        while not done():
            if time.monotonic() > deadline:
                raise GripperError(f"the gripper did not {what} in {self.timeout_s:g} s")
            time.sleep(POLL_S)

    def close(self) -> None:
        """Close the connection."""
        self._sock.close()

    def __enter__(self) -> Self:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""The loopback Robotiq gripper: the URCap's text protocol on port 63352 (``SET NAME VALUE
[NAME VALUE ...]`` answered ``ack``, ``GET NAME`` answered ``NAME VALUE``).  Activation takes a
moment; a move with ``GTO 1`` reaches ``POS`` (0 open, 255 closed), closing stops on an object
(``OBJ 2``) where ``grip_detects``, else at the position asked (``OBJ 3``)."""

from __future__ import annotations

import socket
import threading
import time

from .peer_config import CommandLog, PeerConfig

#: simulated seconds an activation and a full stroke take
ACTIVATION_S, STROKE_S = 0.5, 0.6
#: where the fingers stop on a block
OBJECT_POSITION = 140
VARIABLES = ("ACT", "GTO", "POS", "SPE", "FOR", "STA", "OBJ", "PRE", "FLT")


class GripperServer:
    """Serves the gripper protocol to any number of clients."""

    def __init__(self, config: PeerConfig, log: CommandLog):
        self.config, self.log = config, log
        self.state = {name: 0 for name in VARIABLES}
        self._lock = threading.Lock()
        self._settle_at = 0.0  # monotonic time the running activation or move ends
        self._pending: dict[str, int] = {}
        self._listener = socket.create_server((config.host, config.gripper_port))
        self._clients: list[socket.socket] = []

    def serve_forever(self, closed: threading.Event) -> None:
        """Accept clients until ``closed``."""
        while not closed.is_set():
            try:
                sock, _ = self._listener.accept()
            except OSError:
                return
            self._clients.append(sock)
            threading.Thread(target=self._serve, args=(sock,), daemon=True).start()

    def close(self) -> None:
        """Drop every client and stop listening."""
        for sock in [self._listener, *self._clients]:
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            sock.close()

    def _serve(self, sock: socket.socket) -> None:
        buffer = b""
        try:
            while True:
                chunk = sock.recv(1024)
                if not chunk:
                    return
                buffer += chunk
                while b"\n" in buffer:
                    line, buffer = buffer.split(b"\n", 1)
                    sock.sendall((self.answer(line.decode(errors="replace").strip()) + "\n").encode())
        except OSError:
            return

    def answer(self, line: str) -> str:
        """The reply to one command line."""
        self.log.add("gripper", command=line)
        words = line.split()
        with self._lock:
            self._settle()
            if len(words) == 2 and words[0] == "GET" and words[1] in VARIABLES:
                return f"{words[1]} {self.state[words[1]]}"
            if len(words) >= 3 and words[0] == "SET" and len(words) % 2 == 1:
                pairs = dict(zip(words[1::2], words[2::2]))
                if all(n in VARIABLES[:5] and v.isdigit() for n, v in pairs.items()):
                    self._set({n: int(v) for n, v in pairs.items()})
                    return "ack"
        return "?"

    def _set(self, values: dict[str, int]) -> None:
        scale = self.config.time_scale
        self.state.update({k: v for k, v in values.items() if k in ("SPE", "FOR")})
        if "ACT" in values:
            self.state["ACT"] = values["ACT"]
            self.state["STA"] = 1 if values["ACT"] else 0
            self._pending = {"STA": 3} if values["ACT"] else {}
            self._settle_at = time.monotonic() + ACTIVATION_S / scale
        if "POS" in values:
            self.state["PRE"] = max(0, min(255, values["POS"]))
        if values.get("GTO", self.state["GTO"]) and ("GTO" in values or "POS" in values):
            self.state["GTO"] = 1
            if self.state["STA"] == 3:
                target, closing = self.state["PRE"], self.state["PRE"] > self.state["POS"]
                on_object = closing and self.config.grip_detects and target > OBJECT_POSITION
                self.state["OBJ"] = 0
                self._pending = {"POS": OBJECT_POSITION if on_object else target, "OBJ": 2 if on_object else 3}
                self._settle_at = time.monotonic() + STROKE_S / scale
        elif "GTO" in values:
            self.state["GTO"] = 0

    def _settle(self) -> None:
        if self._pending and time.monotonic() >= self._settle_at:
            self.state.update(self._pending)
            self._pending = {}

"""A loopback UR5e for tests and dry checks: an RTDE server (protocol 2, port 30004) that
``ur_rtde``'s ``RTDEReceiveInterface`` and ``RTDEIOInterface`` talk to as to the arm, the
register-mode program simulated (``peer_arm``), and a Robotiq gripper on port 63352
(``gripper_peer``).  Every command it receives goes to its log.

Run one: ``python -m sct_ur.rtde_peer --host 127.0.0.5 [--log FILE]``; in tests,
``sct_ur.LoopbackPeer`` runs it in a child process.
"""

from __future__ import annotations

import argparse
import socket
import struct
import threading
from dataclasses import dataclass, field
from typing import Any

from . import rtde_wire as wire
from .gripper_peer import GripperServer
from .peer_arm import SimulatedArm
from .peer_config import CommandLog, PeerConfig


@dataclass
class _Recipe:
    names: list[str]
    types: list[str]
    frequency: float = 0.0


@dataclass
class _Client:
    number: int
    sock: socket.socket
    outputs: _Recipe | None = None
    inputs: dict[int, _Recipe] = field(default_factory=dict)
    started: threading.Event = field(default_factory=threading.Event)
    send_lock: threading.Lock = field(default_factory=threading.Lock)

    def send(self, kind: int, payload: bytes = b"") -> None:
        with self.send_lock:
            self.sock.sendall(wire.packet(kind, payload))


class RtdePeer:
    """The loopback controller of one ``PeerConfig``; ``serve_forever`` until ``close``."""

    def __init__(self, config: PeerConfig):
        self.config = config
        self.log = CommandLog(config.log)
        self.arm = SimulatedArm(config, self.log, self.drop)
        self.closed = threading.Event()
        self._clients: list[_Client] = []
        self._claimed: dict[str, int] = {}  # input variable -> client number
        self._packages = 0
        self._lock = threading.Lock()
        self._listener = socket.create_server((config.host, config.port), reuse_port=False)
        self.gripper = GripperServer(config, self.log)

    def serve_forever(self) -> None:
        """Accept connections, run the arm's program and the gripper until ``close``."""
        threading.Thread(target=self.arm.run_program, args=(self.closed,), daemon=True).start()
        threading.Thread(target=self.gripper.serve_forever, args=(self.closed,), daemon=True).start()
        number = 0
        while not self.closed.is_set():
            try:
                sock, _ = self._listener.accept()
            except OSError:
                break
            number += 1
            client = _Client(number, sock)
            with self._lock:
                self._clients.append(client)
            self.log.add("connect", client=number)
            threading.Thread(target=self._serve, args=(client,), daemon=True).start()
        self.closed.wait()

    def drop(self, why: str) -> None:
        """Lose every connection and stop listening, as an arm that went away."""
        if self.closed.is_set():
            return
        self.log.add("drop", why=why)
        self.close()

    def close(self) -> None:
        """Stop serving."""
        self.closed.set()
        for sock in [self._listener, *(c.sock for c in self._clients)]:
            try:
                sock.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            sock.close()
        self.gripper.close()

    # one connection ---------------------------------------------------------------------------
    def _serve(self, client: _Client) -> None:
        try:
            while not self.closed.is_set():
                header = _read(client.sock, wire.HEADER.size)
                size, kind = wire.HEADER.unpack(header)
                self._handle(client, kind, _read(client.sock, size - wire.HEADER.size))
        except (OSError, ConnectionError, struct.error):
            pass
        finally:
            client.started.clear()
            with self._lock:
                self._claimed = {n: c for n, c in self._claimed.items() if c != client.number}
            self.log.add("disconnect", client=client.number)

    def _handle(self, client: _Client, kind: int, payload: bytes) -> None:
        if kind == wire.REQUEST_PROTOCOL_VERSION:
            (version,) = struct.unpack(">H", payload[:2])
            self.log.add("protocol_version", client=client.number, version=version)
            client.send(kind, bytes([version == wire.PROTOCOL_VERSION]))
        elif kind == wire.GET_URCONTROL_VERSION:
            client.send(kind, struct.pack(">4I", *self.config.controller_version))
        elif kind == wire.SETUP_OUTPUTS:
            self._setup_outputs(client, payload)
        elif kind == wire.SETUP_INPUTS:
            self._setup_inputs(client, payload)
        elif kind == wire.START:
            self.log.add("start", client=client.number)
            client.send(kind, bytes([client.outputs is not None or bool(client.inputs)]))
            if client.outputs is not None and not client.started.is_set():
                client.started.set()
                threading.Thread(target=self._publish, args=(client,), daemon=True).start()
        elif kind == wire.PAUSE:
            self.log.add("pause", client=client.number)
            client.started.clear()
            client.send(kind, b"\x01")
        elif kind == wire.DATA_PACKAGE:
            self._data(client, payload)
        elif kind == wire.TEXT_MESSAGE:
            self.log.add("text", client=client.number, text=payload.decode(errors="replace"))
        else:
            self.log.add("unknown", client=client.number, type=kind)

    def _setup_outputs(self, client: _Client, payload: bytes) -> None:
        (frequency,) = struct.unpack(">d", payload[:8])
        names = [n for n in payload[8:].decode().split(",") if n]
        types = [wire.output_type(n) or "NOT_FOUND" for n in names]
        self.log.add("setup_outputs", client=client.number, frequency=frequency, names=names)
        ok = "NOT_FOUND" not in types
        if ok:
            client.outputs = _Recipe(names, types, frequency)
        client.send(wire.SETUP_OUTPUTS, bytes([1 if ok else 0]) + ",".join(types).encode())

    def _setup_inputs(self, client: _Client, payload: bytes) -> None:
        names = [n for n in payload.decode().split(",") if n]
        with self._lock:
            types = []
            for name in names:
                owner = self._claimed.get(name)
                types.append("IN_USE" if owner not in (None, client.number) else wire.input_type(name) or "NOT_FOUND")
            ok = all(t not in ("IN_USE", "NOT_FOUND") for t in types)
            recipe_id = len(client.inputs) + 1 if ok else 0
            if ok:
                client.inputs[recipe_id] = _Recipe(names, types)
                self._claimed.update({name: client.number for name in names})
        self.log.add("setup_inputs", client=client.number, recipe=recipe_id, names=names)
        client.send(wire.SETUP_INPUTS, bytes([recipe_id]) + ",".join(types).encode())

    def _data(self, client: _Client, payload: bytes) -> None:
        recipe = client.inputs.get(payload[0]) if payload else None
        if recipe is None:
            self.log.add("bad_data", client=client.number, recipe=payload[0] if payload else None)
            return
        values = dict(zip(recipe.names, wire.unpack_values(recipe.types, payload[1:])))
        self.log.add("input", client=client.number, recipe=payload[0], values=values)
        with self.arm.lock:
            self.arm.apply(values)

    def _publish(self, client: _Client) -> None:
        recipe = client.outputs
        assert recipe is not None
        period = 1.0 / recipe.frequency if recipe.frequency > 0 else 0.002
        while client.started.is_set() and not self.closed.wait(period):
            with self.arm.lock:
                values = self.arm.values(recipe.names, recipe.types)
            try:
                client.send(wire.DATA_PACKAGE, wire.pack_values(1, recipe.types, values))
            except OSError:
                return
            with self._lock:
                self._packages += 1
                count = self._packages
            if self.config.drop_after_packages is not None and count >= self.config.drop_after_packages:
                self.drop(f"after {count} data packages")


def _read(sock: socket.socket, size: int) -> bytes:
    data = b""
    while len(data) < size:
        chunk = sock.recv(size - len(data))
        if not chunk:
            raise ConnectionError("closed")
        data += chunk
    return data


def serve(config: PeerConfig, ready: Any = None) -> None:
    """Run a peer until it is closed or dropped; ``ready.set()`` once it listens."""
    peer = RtdePeer(config)
    if ready is not None:
        ready.set()
    peer.serve_forever()


def main(argv: list[str] | None = None) -> None:
    """``python -m sct_ur.rtde_peer``: a loopback UR5e in the foreground (Ctrl-C stops it)."""
    parser = argparse.ArgumentParser(prog="python -m sct_ur.rtde_peer", description=__doc__.split("\n\n")[0])
    parser.add_argument("--host", default=PeerConfig.host, help="a loopback address 127.0.0.N (port 30004 is fixed)")
    parser.add_argument("--log", help="write every command received to this JSON-lines file")
    parser.add_argument("--time-scale", type=float, default=1.0, help="simulated motion this many times real time")
    parser.add_argument("--start", type=float, nargs=3, default=PeerConfig.xyz, metavar=("X", "Y", "Z"),
                        help="where the TCP starts, tool down (m; default: the default scene's home)")
    parser.add_argument("--drop-after-motions", type=int, help="drop every connection at this motion")
    args = parser.parse_args(argv)
    config = PeerConfig(host=args.host, log=args.log, time_scale=args.time_scale, xyz=tuple(args.start),
                        drop_after_motions=args.drop_after_motions)
    print(f"loopback UR5e: RTDE on {config.host}:{config.port}, Robotiq gripper on {config.host}:{config.gripper_port}")
    try:
        serve(config)
    except KeyboardInterrupt:
        pass
    except OSError as exc:
        raise SystemExit(f"cannot serve on {config.host}: {exc}") from None


if __name__ == "__main__":
    main()

"""The loopback peer's arm: the controller state it publishes, the inputs it takes, and the
register-mode program (``urscript.register_program``) simulated: a commanded target is reached
in a straight line at the commanded speed, the joints following by inverse kinematics; a
motion whose heartbeat stalls for ``WATCHDOG_S`` of real time is stopped."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any

from . import urscript as ur
from .kinematics import TOOL_DOWN_ROTVEC, joints_for
from .peer_config import CommandLog, PeerConfig
from .rtde_wire import FORMATS

#: the simulated program's period (seconds of simulated time)
TICK_S = 0.008
# controller constants the peer reports: robot RUNNING, safety NORMAL, program PLAYING
ROBOT_RUNNING, SAFETY_NORMAL, PROGRAM_PLAYING = 7, 1, 2


def _zero(kind: str) -> Any:
    """The zero value of RTDE type ``kind``."""
    width = int(FORMATS[kind][:-1] or 1)
    zero = 0.0 if "d" in FORMATS[kind] else (False if kind == "BOOL" else 0)
    return (zero,) * width if width > 1 else zero


class SimulatedArm:
    """Thread-safe state of the loopback UR5e."""

    def __init__(self, config: PeerConfig, log: CommandLog, on_drop: Callable[[str], None]):
        self.config, self.log, self._drop = config, log, on_drop
        self.lock = threading.Lock()
        q = joints_for(config.xyz)
        if q is None:
            raise ValueError(f"the peer's start {config.xyz} has no tool-down joint solution")
        self.q, self.xyz = q, tuple(config.xyz)
        self.registers: dict[str, Any] = {}
        self.digital = {"standard": 0, "configurable": 0, "tool": 0}
        self.speed_slider = 1.0
        self.motions = 0
        self._target: tuple[float, float, float] | None = None
        self._speed = 0.0
        self._seen = 0
        self._beat: Any = None
        self._beat_at = time.monotonic()
        self._start = time.monotonic()

    # outputs --------------------------------------------------------------------------------
    def values(self, names: list[str], types: list[str]) -> list[Any]:
        """The current values of output variables ``names`` of RTDE ``types``."""
        pose = (*self.xyz, *TOOL_DOWN_ROTVEC)
        known = {
            "timestamp": time.monotonic() - self._start, "actual_q": self.q, "target_q": self.q,
            "actual_TCP_pose": pose, "target_TCP_pose": pose, "robot_mode": ROBOT_RUNNING,
            "safety_mode": SAFETY_NORMAL, "safety_status": SAFETY_NORMAL, "runtime_state": PROGRAM_PLAYING,
            "robot_status_bits": 0b11, "safety_status_bits": 0b1, "speed_scaling": 1.0,
            "target_speed_fraction": self.speed_slider, "joint_temperatures": (30.0,) * 6,
            "actual_main_voltage": 48.0, "actual_robot_voltage": 48.0, "joint_mode": (253,) * 6,
            "actual_digital_output_bits": self.digital["standard"] | self.digital["configurable"] << 8
            | self.digital["tool"] << 16,
        }
        known.update(self.registers)
        return [known[name] if name in known else _zero(kind) for name, kind in zip(names, types)]

    # inputs ---------------------------------------------------------------------------------
    def apply(self, values: dict[str, Any]) -> None:
        """Take one data package's input values, as the controller does."""
        for side in ("standard", "configurable", "tool"):
            mask = values.get(f"{side}_digital_output_mask")
            if mask:
                level = values.get(f"{side}_digital_output", 0)
                self.digital[side] = (self.digital[side] & ~mask) | (level & mask)
        if values.get("speed_slider_mask"):
            self.speed_slider = float(values.get("speed_slider_fraction", self.speed_slider))
        for name, value in values.items():
            if "_register_" in name:
                self.registers[name] = value

    # the register-mode program ----------------------------------------------------------------
    def run_program(self, stop: threading.Event) -> None:
        """Simulate the register-mode program until ``stop`` is set."""
        self._out(ur.OUT_STATUS, ur.IDLE)
        while not stop.wait(TICK_S / self.config.time_scale):
            with self.lock:
                self._step()

    def _register(self, kind: str, number: int, default: Any = 0) -> Any:
        return self.registers.get(f"input_{kind}_register_{number}", default)

    def _step(self) -> None:
        seq = self._register("int", ur.IN_SEQ)
        if seq != self._seen:
            self._seen = seq
            self._command(seq, self._register("int", ur.IN_COMMAND))
        beat = self._register("int", ur.IN_HEARTBEAT)
        if beat != self._beat:
            self._beat, self._beat_at = beat, time.monotonic()
        if self._target is not None and time.monotonic() - self._beat_at > ur.WATCHDOG_S:
            self.log.add("watchdog", seq=self._seen, xyz=list(self.xyz))
            self._target = None
            self._out(ur.OUT_STATUS, ur.STOPPED)
            self._out(ur.OUT_DONE, self._seen)
        if self._target is not None and self.config.arrive:
            self._advance()

    def _out(self, number: int, value: int) -> None:
        self.registers[f"output_int_register_{number}"] = value

    def _command(self, seq: int, command: int) -> None:
        if command != ur.MOVE:
            self._target = None
            self.log.add("stop", seq=seq)
            self._out(ur.OUT_STATUS, ur.STOPPED)
            self._out(ur.OUT_DONE, seq)
            return
        if self.config.drop_after_motions is not None and self.motions >= self.config.drop_after_motions:
            self._drop(f"after {self.motions} motions")
            return
        self.motions += 1
        target = tuple(float(self._register("double", n, 0.0)) for n in (ur.IN_X, ur.IN_Y, ur.IN_Z))
        self._speed = float(self._register("double", ur.IN_SPEED, 0.0))
        acceleration = float(self._register("double", ur.IN_ACCELERATION, 0.0))
        self.log.add("motion", seq=seq, target=list(target), speed=self._speed, acceleration=acceleration)
        self._target = target  # type: ignore[assignment]
        self._out(ur.OUT_STATUS, ur.MOVING)

    def _advance(self) -> None:
        assert self._target is not None
        gap = [t - x for t, x in zip(self._target, self.xyz)]
        distance = math.sqrt(sum(g * g for g in gap))
        step = self._speed * TICK_S
        if distance <= step or distance < 1e-9:
            xyz = self._target
        else:
            xyz = tuple(x + g * step / distance for x, g in zip(self.xyz, gap))
        q = joints_for(xyz, near=self.q)
        if q is None:  # the arm cannot go there: a real controller faults; the peer stops
            self.log.add("fault", reason="no inverse kinematics", xyz=list(xyz))
            self._target = None
            self._out(ur.OUT_STATUS, ur.STOPPED)
            return
        self.xyz, self.q = tuple(xyz), q  # type: ignore[assignment]
        if xyz == self._target:
            self._target = None
            self._out(ur.OUT_STATUS, ur.ARRIVED)
            self._out(ur.OUT_DONE, self._seen)

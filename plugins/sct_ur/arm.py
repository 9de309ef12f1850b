"""The two ways the backend moves the UR5e, each one straight-line tool-down TCP motion at a
time, bounded by ``MotionLimits`` and stopped (``stopL``) at its time-out:

* ``RegisterArm`` (``mode="registers"``): the target goes to input registers through
  ``RTDEIOInterface``, the arm's register-mode program (``urscript.register_program``) moves
  and answers in output registers read through ``RTDEReceiveInterface``.  Fully RTDE: the
  loopback peer runs it.
* ``MoveLArm`` (``mode="movel"``): ``RTDEControlInterface.moveL`` (ur-rtde uploads its own
  control script).  Needs the arm itself (the dashboard server and the script interfaces).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

from sct_robot import format_xyz

from . import urscript as ur
from .errors import ConnectionLost, MotionTimeout, UrError
from .kinematics import tcp_pose
from .limits import MotionLimits
from .link import PROGRAM_PLAYING, Receiver, call, close_writer, open_interface

#: how close the TCP must end to its target (m)
TOLERANCE = 0.002
#: seconds between polls of a running motion
POLL_S = 0.005
#: seconds a stop is given to be acknowledged
STOP_WAIT_S = 2.0


def _distance(a: Sequence[float], b: Sequence[float]) -> float:
    return math.dist(tuple(a)[:3], tuple(b)[:3])


where = format_xyz  # ``(x, y, z)`` to the millimetre, for messages


class RegisterArm:
    """Register mode (see the module docstring) at ``host``."""

    mode = "registers"

    def __init__(self, host: str, frequency: float = 125.0):
        self.host = host
        self.receiver = Receiver(host, frequency)
        self.lost = False
        try:
            self.io = open_interface("rtde_io", "RTDEIOInterface", host)
        except ConnectionLost:
            self.receiver.close()
            raise
        if self.receiver.read("getRuntimeState") != PROGRAM_PLAYING:
            self.close()
            raise UrError(f"no program is running on the UR5e at {host}: start the register-mode program "
                          "(sct_ur.register_program(), docs/robot-ur.md) first")
        self.seq = int(self.receiver.read("getOutputIntRegister", ur.OUT_DONE))
        self.heartbeat, self._beat_at = 0, 0.0

    def move(self, xyz: Sequence[float], limits: MotionLimits) -> None:
        """Move the TCP to ``xyz`` in a straight line, tool down; ``MotionTimeout`` (after
        stopping the arm) where it takes longer than the limits allow."""
        self.receiver.check_ready()
        start = self.receiver.tcp()
        timeout = limits.timeout_for(_distance(start, xyz))
        values = (*map(float, xyz), float(limits.speed), float(limits.acceleration))
        for register, value in zip((ur.IN_X, ur.IN_Y, ur.IN_Z, ur.IN_SPEED, ur.IN_ACCELERATION), values):
            self._write("setInputDoubleRegister", register, value)
        self._write("setInputIntRegister", ur.IN_COMMAND, ur.MOVE)
        self._beat()
        self.seq += 1
        self._write("setInputIntRegister", ur.IN_SEQ, self.seq)
        status = self._wait(self.seq, timeout)
        if status is None:
            self.stop()
            raise MotionTimeout(f"the arm did not reach {where(xyz)} in {timeout:.1f} s: stopped it")
        tcp = self.receiver.tcp()
        if status != ur.ARRIVED or _distance(tcp, xyz) > TOLERANCE:
            raise UrError(f"the arm stopped at {where(tcp[:3])}, short of {where(xyz)} "
                          f"(program status: {ur.STATUS_NAMES.get(status, status)})")

    def stop(self) -> None:
        """Tell the program to stop the arm (``stopl``) and wait for it to say so."""
        self._write("setInputIntRegister", ur.IN_COMMAND, ur.STOP)
        self.seq += 1
        self._write("setInputIntRegister", ur.IN_SEQ, self.seq)
        self._wait(self.seq, STOP_WAIT_S)

    def _wait(self, seq: int, timeout: float) -> int | None:
        """The program's status once it has finished command ``seq``; ``None`` at the time-out."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.receiver.read("getOutputIntRegister", ur.OUT_DONE) == seq:
                return int(self.receiver.read("getOutputIntRegister", ur.OUT_STATUS))
            if time.monotonic() - self._beat_at >= ur.HEARTBEAT_S:
                self._beat()
                self.receiver.check_ready()  # a protective stop on the way is named
            time.sleep(POLL_S)
        return None

    def _beat(self) -> None:
        """Change the heartbeat register: the program stops a motion whose heartbeat stalls."""
        self.heartbeat += 1
        self._write("setInputIntRegister", ur.IN_HEARTBEAT, self.heartbeat)
        self._beat_at = time.monotonic()

    def _write(self, method: str, register: int, value: float) -> None:
        try:
            call(self.io, self.host, f"{method}({register})", getattr(self.io, method), register, value)
        except ConnectionLost:
            self.lost = True
            raise

    def close(self) -> None:
        """Disconnect."""
        self.lost = self.lost or not self.receiver.interface.isConnected()
        close_writer(self.io, self.lost)
        self.receiver.close()


class MoveLArm:
    """``moveL`` mode (see the module docstring) at ``host``: needs the arm itself."""

    mode = "movel"

    def __init__(self, host: str, frequency: float = 125.0):
        self.host = host
        self.receiver = Receiver(host, frequency)
        self.lost = False
        try:
            self.control = open_interface("rtde_control", "RTDEControlInterface", host, frequency)
        except ConnectionLost:
            self.receiver.close()
            raise

    def move(self, xyz: Sequence[float], limits: MotionLimits) -> None:
        """As ``RegisterArm.move``, by an asynchronous ``moveL`` watched until it ends."""
        self.receiver.check_ready()
        pose = list(tcp_pose(xyz))
        if not self._call("isPoseWithinSafetyLimits", self.control.isPoseWithinSafetyLimits, pose,
                          command=False):
            raise UrError(f"the target {where(xyz)} is outside the arm's own safety limits (its safety planes)")
        timeout = limits.timeout_for(_distance(self.receiver.tcp(), xyz))
        self._call("moveL", self.control.moveL, pose, float(limits.speed), float(limits.acceleration), True)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            progress = self._call("getAsyncOperationProgress", self.control.getAsyncOperationProgress,
                                  command=False)
            if progress < 0 and _distance(self.receiver.tcp(), xyz) <= TOLERANCE:
                return
            self.receiver.check_ready()  # a protective stop on the way is named
            time.sleep(POLL_S)
        self._call("stopL", self.control.stopL, float(limits.acceleration), False)
        raise MotionTimeout(f"the arm did not reach {where(xyz)} in {timeout:.1f} s: stopped it (stopL)")

    def _call(self, what: str, method: Callable[..., Any], *args: Any, command: bool = True) -> Any:
        try:
            return call(self.control, self.host, what, method, *args, command=command)
        except ConnectionLost:
            self.lost = True
            raise

    def close(self) -> None:
        """Stop ur-rtde's control script and disconnect."""
        self.lost = self.lost or not self.receiver.interface.isConnected()
        if not self.lost:
            try:
                self.control.stopScript()
            except RuntimeError:
                self.lost = True
        close_writer(self.control, self.lost)
        self.receiver.close()


ARMS = {"registers": RegisterArm, "movel": MoveLArm}


def connect_arm(mode: str, host: str, frequency: float = 125.0) -> RegisterArm | MoveLArm:
    """The arm at ``host`` driven in ``mode`` (``registers`` or ``movel``)."""
    if mode not in ARMS:
        raise UrError(f"UR5e mode {mode!r}: use one of {', '.join(ARMS)}")
    return ARMS[mode](host, frequency)

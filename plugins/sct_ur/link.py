"""ur-rtde interfaces held safely: every read checks the link first, and an interface whose
link was lost is never destroyed (ur-rtde 1.6's ``RTDEIOInterface`` and
``RTDEControlInterface`` call ``std::terminate`` from their destructors when their socket is
gone: the whole Python process would abort)."""

from __future__ import annotations

import ctypes
import time
from collections.abc import Callable
from typing import Any

from .errors import ConnectionLost
from .extra import need

#: seconds to wait for the first state package
FIRST_STATE_S = 2.0
#: controller states the arm must be in to move: robot mode RUNNING, safety mode NORMAL
ROBOT_RUNNING, SAFETY_NORMAL, PROGRAM_PLAYING = 7, 1, 2


def keep(interface: Any) -> None:
    """Never destroy ``interface`` (a lost link's destructor would abort the process); its
    socket is released when the process ends."""
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(interface))


def open_interface(module: str, cls: str, host: str, *args: Any) -> Any:
    """``module.cls(host, *args)``, or ``ConnectionLost`` naming the arm."""
    factory = getattr(need(module), cls)
    try:
        return factory(host, *args)
    except RuntimeError as exc:
        raise ConnectionLost(f"cannot reach the UR5e at {host} ({cls}): {exc}") from None


class Receiver:
    """``RTDEReceiveInterface`` at ``host`` (``frequency`` Hz): reads that fail once the link is lost."""

    def __init__(self, host: str, frequency: float):
        self.host = host
        self.interface = open_interface("rtde_receive", "RTDEReceiveInterface", host, frequency)
        deadline = time.monotonic() + FIRST_STATE_S
        while self.read("getTimestamp") <= 0.0:
            if time.monotonic() > deadline:
                self.close()
                raise ConnectionLost(f"the UR5e at {host} sent no state in {FIRST_STATE_S:g} s")
            time.sleep(0.005)

    def read(self, getter: str, *args: Any) -> Any:
        """``interface.getter(*args)``; ``ConnectionLost`` where the link is down."""
        if not self.interface.isConnected():
            raise ConnectionLost(f"lost the connection to the UR5e at {self.host}")
        try:
            return getattr(self.interface, getter)(*args)
        except RuntimeError as exc:
            raise ConnectionLost(f"lost the connection to the UR5e at {self.host}: {exc}") from None

    def tcp(self) -> tuple[float, ...]:
        """The actual TCP pose ``[x, y, z, rx, ry, rz]``."""
        return tuple(self.read("getActualTCPPose"))

    def joints(self) -> tuple[float, ...]:
        """The actual joint positions (rad)."""
        return tuple(self.read("getActualQ"))

    def check_ready(self) -> None:
        """A ``UrError`` naming the mode where the arm may not move now."""
        from .errors import UrError

        robot, safety = self.read("getRobotMode"), self.read("getSafetyMode")
        if robot != ROBOT_RUNNING:
            raise UrError(f"the UR5e at {self.host} is not running (robot mode {robot}): power it on and release "
                          "the brakes")
        if safety != SAFETY_NORMAL:
            raise UrError(f"the UR5e at {self.host} is in safety mode {safety} (a protective or emergency stop): "
                          "clear it on the teach pendant")

    def close(self) -> None:
        """Disconnect (the receive interface is safe to destroy either way)."""
        try:
            if self.interface.isConnected():
                self.interface.disconnect()
        except RuntimeError:
            pass


def call(interface: Any, host: str, what: str, method: Callable[..., Any], *args: Any,
         command: bool = True) -> Any:
    """``method(*args)`` of a writing interface; where it fails (raises, or for a ``command``
    returns ``False``: not sent), the interface is kept (see ``keep``) and ``ConnectionLost`` raised."""
    try:
        result = method(*args)
    except RuntimeError as exc:
        keep(interface)
        raise ConnectionLost(f"lost the connection to the UR5e at {host} ({what}): {exc}") from None
    if command and result is False:
        keep(interface)
        raise ConnectionLost(f"lost the connection to the UR5e at {host} ({what} was not sent)")
    return result


def close_writer(interface: Any, lost: bool) -> None:
    """Disconnect a writing interface, or keep it where its link is (or may be) lost."""
    if lost:
        keep(interface)
        return
    try:
        interface.disconnect()
    except RuntimeError:
        keep(interface)

"""The UR5e backend's errors: each names what failed; the backend turns them into a report
that names the step."""

from __future__ import annotations

from sct_sdk.errors import SctError


class UrError(SctError):
    """Something the UR5e backend refused or could not do."""


class ConnectionLost(UrError):
    """The arm or the gripper stopped answering (RTDE or the gripper's socket)."""


class MotionTimeout(UrError):
    """A motion did not finish in its time: the arm was told to stop."""


class GripperError(UrError):
    """The gripper did not do what it was told (not activated, closed on nothing, ...)."""

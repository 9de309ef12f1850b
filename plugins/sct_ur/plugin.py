"""Registers the ``ur5e`` robot backend (ur-rtde loads on first use, never when the plugin loads)."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_robot_backends(sct, register):
    from .backend import Ur5eBackend

    register(Ur5eBackend(sct))

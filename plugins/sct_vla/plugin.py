"""Registers the ``vla`` robot backend (pybullet, numpy and websockets load on first use)."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_robot_backends(sct, register):
    from .backend import VlaBackend

    register(VlaBackend(sct))

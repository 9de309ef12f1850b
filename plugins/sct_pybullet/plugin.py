"""Registers the ``pybullet`` robot backend and perception backend (pybullet loads on first use)."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_robot_backends(sct, register):
    from .backend import PyBulletBackend

    register(PyBulletBackend(sct))


@hookimpl
def sct_register_perception_backends(sct, register):
    from .backend import PyBulletPerception

    register(PyBulletPerception(sct))

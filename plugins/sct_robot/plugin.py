"""Registers the perception backends of ``sct_robot``."""

from __future__ import annotations

from sct_sdk import hookimpl

from .vlm import VlmPerception


@hookimpl
def sct_register_perception_backends(sct, register):
    register(VlmPerception(sct))

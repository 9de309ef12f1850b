"""Hook implementations of the sct_fast_downward plugin."""

from __future__ import annotations

from sct_sdk import hookimpl

from .planner import FastDownwardPlanner


@hookimpl
def sct_register_planners(sct, register):
    register(FastDownwardPlanner(sct))

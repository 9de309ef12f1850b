"""Hook implementations of the sct_fast_downward plugin."""

from __future__ import annotations

from sct_sdk import hookimpl


class FastDownward:
    """The ``fast-downward`` planner as registered: ``FastDownwardPlanner`` (the driver, its
    output parsing) is imported on the first ``solve``, not when the planners are listed."""

    name = "fast-downward"
    supports_optimal = True

    def __init__(self, sct):
        self.sct = sct
        self._planner = None

    def solve(self, task, options):
        if self._planner is None:
            from .planner import FastDownwardPlanner

            self._planner = FastDownwardPlanner(self.sct)
        return self._planner.solve(task, options)


@hookimpl
def sct_register_planners(sct, register):
    register(FastDownward(sct))

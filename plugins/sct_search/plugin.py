"""Hook implementations of the sct_search plugin: the built-in grounded planners."""

from sct_sdk import hookimpl

from .planners import AstarPlanner, GbfsPlanner


@hookimpl
def sct_register_planners(register):
    register(GbfsPlanner())
    register(AstarPlanner())

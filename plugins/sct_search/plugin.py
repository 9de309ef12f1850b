"""Hook implementations of the sct_search plugin: the built-in grounded planners."""

from sct_sdk import hookimpl


@hookimpl
def sct_register_planners(register):
    from .planners import AstarPlanner, GbfsPlanner  # on first use of the planners, not when the plugin loads

    register(GbfsPlanner())
    register(AstarPlanner())

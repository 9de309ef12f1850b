"""The hook implementations of sct-example: what sct calls when it loads this plugin."""

from __future__ import annotations

from sct_sdk import hookimpl

from .bfs import BreadthFirstPlanner
from .json_plan import read_json_plan


@hookimpl
def sct_register_planners(register):
    register(BreadthFirstPlanner())


@hookimpl  # runs before the built-in reader, which is trylast: it claims every text
def sct_parse_plan(text):  # an implementation takes only the hook arguments it needs
    return read_json_plan(text)


@hookimpl
def sct_register_cot_writers(sct, register):
    from .countdown import CountdownCotWriter  # imported when the writers are first asked for

    register(CountdownCotWriter(sct))


@hookimpl
def sct_register_commands(cli):
    from .commands import bfs

    cli.add_command(bfs)

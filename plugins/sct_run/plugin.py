"""Hook implementations of the sct_run plugin: the main job, ``sct run``."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_commands(cli):
    from .cli import run_command

    cli.add_command(run_command)

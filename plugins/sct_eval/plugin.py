"""Hook implementations of the sct_eval plugin: the ``sct eval`` command."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_commands(cli):
    from .cli import eval_command

    cli.add_command(eval_command)

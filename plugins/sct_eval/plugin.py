"""Hook implementations of the sct_eval plugin: the ``sct eval`` command."""

from __future__ import annotations

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "eval", "sct_eval.cli:eval_command",
        "Evaluate models on planning suites: success rate, progress score, token cost, failures."))

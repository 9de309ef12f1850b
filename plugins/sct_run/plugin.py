"""Hook implementations of the sct_run plugin: the main job, ``sct run``."""

from __future__ import annotations

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "run", "sct_run.cli:run_command",
        "Run a recipe end to end: domain, training data, SFT / RL / DPO, evaluation, report."))

"""The ``sct`` command-line interface: thin commands over the SDK.

Data goes to stdout (``--json`` where useful); progress and tables go to stderr.
Errors a user can fix print one line and exit 2; no traceback unless ``SCT_DEBUG=1``.
"""

from __future__ import annotations

import os
import sys

import click

from sct_sdk.errors import SctError

from .commands import plugins_command, solve_command, validate_command
from .conformance import conformance_command


class SctGroup(click.Group):
    """The root group: loads plugin commands lazily and turns errors into one clear line."""

    _plugins_loaded = False

    def _load_plugin_commands(self) -> None:
        if not self._plugins_loaded:
            self._plugins_loaded = True
            from sct_sdk import default_sct

            default_sct().hook.sct_register_commands(cli=self)

    def list_commands(self, ctx: click.Context) -> list[str]:
        self._load_plugin_commands()
        return super().list_commands(ctx)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        command = super().get_command(ctx, name)
        if command is None:
            self._load_plugin_commands()
            command = super().get_command(ctx, name)
        return command

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except SctError as exc:
            _fail(str(exc), exc.exit_code)
        except (click.exceptions.Exit, click.ClickException, click.Abort, KeyboardInterrupt):
            raise
        except Exception as exc:  # a bug: still no traceback for the user unless asked
            if os.environ.get("SCT_DEBUG"):
                raise
            _fail(f"internal error: {type(exc).__name__}: {exc} (set SCT_DEBUG=1 for a traceback)", 2)


def _fail(message: str, code: int) -> None:
    click.echo(f"error: {message}", err=True)
    sys.exit(code)


@click.group(cls=SctGroup)
@click.version_option(package_name="sct", prog_name="sct")
def cli() -> None:
    """sct: teach language models to plan from the symbolic domains they write."""


cli.add_command(plugins_command)
cli.add_command(solve_command)
cli.add_command(validate_command)
cli.add_command(conformance_command)


def main() -> None:
    try:
        cli(standalone_mode=True)
    except SctError as exc:  # plugin loading happens before a command runs
        _fail(str(exc), exc.exit_code)

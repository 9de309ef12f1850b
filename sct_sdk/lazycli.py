"""Plugin commands that import their module when they run, not when ``sct --help`` lists them.

    @hookimpl
    def sct_register_commands(cli):
        cli.add_command(lazy_command("eval", "sct_eval.cli:eval_command", "Evaluate models on suites."))

``sct --help`` shows the name and the one-line help given here; ``sct eval ...`` (its own
``--help`` included) imports ``sct_eval.cli`` and hands the arguments to the real
``eval_command``, a click command or group. ``tests/test_startup_guard.py`` checks that every
built-in lazy command's line is the first line of the real command's help.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any


def load_target(target: str) -> Any:
    """The object ``"package.module:attr"`` names."""
    module, _, attr = target.partition(":")
    return getattr(import_module(module), attr)


def lazy_command(name: str, target: str, help: str, *, hidden: bool = False) -> Any:
    """A ``click.Command`` named ``name`` that stands for the command ``target``
    (``"package.module:attr"``) and imports it on first use."""
    import click

    class LazyCommand(click.Command):
        def __init__(self) -> None:
            super().__init__(name, help=help, hidden=hidden, add_help_option=False)
            self.target = target
            self._real: click.Command | None = None

        @property
        def real(self) -> click.Command:
            if self._real is None:
                self._real = load_target(self.target)
            return self._real

        def make_context(self, info_name, args, parent=None, **extra):  # the real command parses and runs
            return self.real.make_context(info_name, args, parent=parent, **extra)

        def invoke(self, ctx):
            return self.real.invoke(ctx)

        def get_help(self, ctx) -> str:
            return self.real.get_help(ctx)

        def to_info_dict(self, ctx) -> dict[str, Any]:
            return self.real.to_info_dict(ctx)

        def main(self, *args, **kwargs):
            return self.real.main(*args, **kwargs)

    return LazyCommand()

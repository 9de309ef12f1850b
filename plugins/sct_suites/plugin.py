"""Hook implementations of the sct_suites plugin: domains, suites, CLI."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_domain_sources(register):
    from .catalog import BUILTIN_DOMAINS

    for source in BUILTIN_DOMAINS:
        register(source)


@hookimpl
def sct_register_suites(register):
    from .catalog import SUITES

    for suite in SUITES:
        register(suite)


@hookimpl
def sct_register_commands(cli):
    from .cli import suite_group

    cli.add_command(suite_group)

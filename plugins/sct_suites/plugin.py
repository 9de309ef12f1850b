"""Hook implementations of the sct_suites plugin: domains, suites, CLI."""

from __future__ import annotations

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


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
    cli.add_command(lazy_command(
        "suite", "sct_suites.cli:suite_group",
        "Evaluation suites: Blocksworld Classic/Hard/Align and the unseen domains."))

"""Hook implementations of the sct_induce plugin: the ``induced`` domain source and ``sct domain``."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_domain_sources(sct, register):
    from .source import InducedDomainSource

    register(InducedDomainSource(sct=sct))


@hookimpl
def sct_register_commands(cli):
    from .cli import domain_group

    cli.add_command(domain_group)

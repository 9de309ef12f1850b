"""Hook implementations of the sct_induce plugin: the ``induced`` domain source and ``sct domain``."""

from __future__ import annotations

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


@hookimpl
def sct_register_domain_sources(sct, register):
    from .source import InducedDomainSource

    register(InducedDomainSource(sct=sct))


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "domain", "sct_induce.cli:domain_group", "Planning domains: induce one with a language model."))

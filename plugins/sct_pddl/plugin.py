"""Hook implementations of the PDDL front-end plugin."""

from __future__ import annotations

from sct_sdk import hookimpl

from . import reader, writer


@hookimpl
def sct_parse_domain(text: str, filename: str):
    return reader.parse_domain(text, filename)


@hookimpl
def sct_parse_problem(text: str, filename: str, domain):
    return reader.parse_problem(text, domain, filename)


@hookimpl
def sct_write_domain(domain):
    return writer.write_domain(domain)


@hookimpl
def sct_write_problem(problem, domain):
    return writer.write_problem(problem, domain)

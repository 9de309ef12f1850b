"""Hook implementations of the PDDL front-end plugin.

The readers are ``trylast``: they accept any text and explain what is wrong with it, so
readers of other formats, from other plugins, get their chance first.  The writers are
``trylast`` too: another plugin's writer wins whatever the order the plugins were registered in.
"""

from __future__ import annotations

from sct_sdk import hookimpl

# The readers and writers import on the first call: loading the plugin stays cheap.


@hookimpl(trylast=True)
def sct_parse_domain(text: str, filename: str):
    from . import api

    return api.parse_domain(text, filename)


@hookimpl(trylast=True)
def sct_parse_problem(text: str, filename: str, domain):
    from . import api

    return api.parse_problem(text, domain, filename)


@hookimpl(trylast=True)
def sct_write_domain(domain):
    from . import api

    return api.write_domain(domain)


@hookimpl(trylast=True)
def sct_write_problem(problem, domain):
    from . import api

    return api.write_problem(problem, domain)


@hookimpl(trylast=True)
def sct_parse_plan(text: str, task):
    from . import plan_formats

    return plan_formats.read_plan(text, task)

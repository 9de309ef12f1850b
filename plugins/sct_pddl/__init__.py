"""The PDDL front end: a located reader for LLM-written PDDL, tarski checks, writing, plan formats.

Public API::

    parse_domain(text, filename) -> Domain
    parse_problem(text, domain, filename) -> Problem
    load_task(domain_path, problem_path) -> Task
    write_domain(domain) -> str, write_problem(problem, domain) -> str
    read_plan(text, task=None) -> Plan, extract_final(text), format_plan_ipc(plan), format_plan_list(plan)
    read_state_list(text, task=None) -> frozenset[Atom], format_state_list(state)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "load_task": "api", "parse_domain": "api", "parse_problem": "api", "write_domain": "api", "write_problem": "api",
    "extract_final": "plan_formats", "format_plan_ipc": "plan_formats", "read_plan": "plan_formats",
    "read_plan_ipc": "plan_formats", "read_plan_list": "plan_formats", "read_state_list": "plan_formats",
    "format_plan_list": "_listformat", "format_state_list": "_listformat",
}

if TYPE_CHECKING:
    from sct_sdk.listformat import format_plan as format_plan_list
    from sct_sdk.listformat import format_state as format_state_list

    from .api import load_task, parse_domain, parse_problem, write_domain, write_problem
    from .plan_formats import (
        extract_final,
        format_plan_ipc,
        read_plan,
        read_plan_ipc,
        read_plan_list,
        read_state_list,
    )

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = [
    "parse_domain", "parse_problem", "load_task", "write_domain", "write_problem",
    "read_plan", "read_plan_ipc", "read_plan_list", "extract_final",
    "format_plan_ipc", "format_plan_list", "read_state_list", "format_state_list",
]

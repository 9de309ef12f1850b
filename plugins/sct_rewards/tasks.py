"""Dataset row -> task, parsed once per distinct problem."""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError
from sct_sdk.model import Domain, Plan, Task

if TYPE_CHECKING:
    from sct_sdk.host import Sct


class TaskCache:
    """Tasks keyed by ``(domain name, problem PDDL)``, and parsed reference plans.  A task lives
    as long as the cache, and with it the validator's compiled form of it.

    A row's domain is, in this order: ``domains[name]`` given here, the row's ``domain_pddl``
    text when the dataset has that column, or the built-in domain source of that name.
    """

    def __init__(self, sct: Sct, domains: Mapping[str, Domain] | None = None):
        self.sct = sct
        self._domains: dict[str, Domain] = dict(domains or {})
        self._tasks: dict[tuple[str, str], Task] = {}
        self._references: dict[str, Plan] = {}

    def domain(self, name: str, domain_pddl: str | None = None) -> Domain:
        found = self._domains.get(name)
        if found is None:
            if domain_pddl is not None:
                found = self.sct.parse_domain(domain_pddl, f"{name}.pddl")
            elif name in self.sct.domain_sources:
                found = self.sct.domain_sources.get(name).load_domain()
            else:
                raise SctError(
                    f"domain '{name}' is neither given, nor in a 'domain_pddl' column, nor a built-in domain"
                )
            self._domains[name] = found
        return found

    def task(
        self, domain: str, problem_pddl: str, domain_pddl: str | None = None
    ) -> Task:
        """One problem's task (parsed on first use only)."""
        key = (domain, problem_pddl)
        found = self._tasks.get(key)
        if found is None:
            parsed = self.domain(domain, domain_pddl)
            problem = self.sct.parse_problem(problem_pddl, parsed, f"{domain}-problem.pddl")
            found = self._tasks[key] = Task(parsed, problem)
        return found

    def reference(self, plan_text: str) -> Plan:
        """A reference plan from the dataset's ``plan`` column (list format), parsed once."""
        found = self._references.get(plan_text)
        if found is None:
            found = self._references[plan_text] = self.sct.parse_plan(plan_text)
        return found

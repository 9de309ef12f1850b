"""Embedding sct in an agent: one planning task, its typed operations and its task-bound tools.

``PlannerSession(sct, domain, problem)`` works only through the ``Sct`` it is given (its
parsers, planners, validators and tools registry), so two sessions on two ``Sct`` instances
with different plugins live side by side in one process.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from .grounding import SuccessorGenerator, compile_task
from .host import Sct
from .model import Domain, Plan, Problem, State, Step, Task
from .planners import SearchResult
from .tools import Tool, ToolResult, unknown_tool
from .validators import ValidationResult

#: the tool parameters a session fills in with its own task
TASK_ARGUMENTS = ("domain", "problem")


def with_state(task: Task, state: State | None) -> Task:
    """``task`` with ``state`` (when given) as its initial state."""
    return task if state is None else Task(task.domain, replace(task.problem, init=frozenset(state)))


def applicable_steps(task: Task, state: State | None = None) -> list[Step]:
    """The ground actions applicable in ``state`` (default: the task's initial state)."""
    compiled = compile_task(with_state(task, state))
    return [compiled.steps[op] for op in SuccessorGenerator(compiled).applicable(compiled.init)]


def check_plan_tool(validate: Callable[[str], ValidationResult]) -> Tool:
    """``check_plan(plan)``: one task's validator as a tool (``validate`` judges a plan's text), the
    tool of the tool-critique loop; its result is ``ValidationResult.to_dict()``."""

    def check_plan(plan: str) -> dict[str, Any]:
        """Check a draft plan for this task: whether it solves it; else the first step that cannot be applied (its index from 0, the action, the unsatisfied preconditions) or the goals still missing.

        Args:
            plan: The plan in the format of the final answer (a list such as [[pick-up, 3, 1, 0]]), IPC lines, or <FINAL>...</FINAL>.
        """
        return validate(plan).to_dict()

    return Tool.from_function(check_plan)


class PlannerSession:
    """One planning task on one ``Sct``: solve, validate, explore, and the same as LLM tools.

    ``domain`` and ``problem`` are PDDL texts or parsed objects.
    """

    def __init__(self, sct: Sct, domain: str | Domain, problem: str | Problem):
        self.sct = sct
        parsed = domain if isinstance(domain, Domain) else sct.parse_domain(domain, "domain.pddl")
        self.task = Task(parsed, problem if isinstance(problem, Problem)
                         else sct.parse_problem(problem, parsed, "problem.pddl"))
        self._given = {"domain": domain, "problem": problem}

    @functools.cached_property
    def texts(self) -> dict[str, str]:
        """The PDDL texts the task-bound tools pass on (written from the parsed task where none was given)."""
        domain, problem = self._given["domain"], self._given["problem"]
        return {
            "domain": domain if isinstance(domain, str) else self.sct.write_domain(self.task.domain),
            "problem": problem if isinstance(problem, str) else self.sct.write_problem(self.task.problem, self.task.domain),
        }

    def solve(self, planner: str = "gbfs", **options: Any) -> SearchResult:
        """Plan with the named planner; ``options`` are ``SolveOptions`` fields."""
        return self.sct.solve(self.task, planner, **options)

    def validate(self, plan: Plan | str) -> ValidationResult:
        """Judge a plan (a ``Plan`` or its text in any format ``sct.parse_plan`` reads)."""
        return self.sct.validate(self.task, self._plan(plan))

    def applicable(self, state: State | None = None) -> list[Step]:
        """The ground actions applicable in ``state`` (default: the initial state)."""
        return applicable_steps(self.task, state)

    def simulate(self, actions: Plan | str, state: State | None = None) -> ValidationResult:
        """Run ``actions`` from ``state`` (default: the initial state); ``states`` holds every state reached."""
        return self.sct.validate(with_state(self.task, state), self._plan(actions))

    @functools.cached_property
    def _tools(self) -> dict[str, Tool]:
        return {tool.name: self._bind(tool) for tool in self.sct.tools}

    def tools(self) -> list[Tool]:
        """The registered tools with this task's ``domain`` / ``problem`` arguments filled in."""
        return list(self._tools.values())

    def call(self, name: str, arguments: str | dict[str, Any] | None) -> ToolResult:
        """Run a model's call of a task-bound tool; never raises."""
        tool = self._tools.get(name)
        return unknown_tool(name, self._tools) if tool is None else tool.invoke(arguments)

    def check_tool(self) -> Tool:
        """``check_plan(plan)`` for this task: ``validate_plan`` bound to it, under the name the
        tool-critique loop gives it (independent of the registered tools)."""
        return check_plan_tool(self.validate)

    def _bind(self, tool: Tool) -> Tool:
        properties = tool.parameters.get("properties", {})
        bound = {name: self.texts[name] for name in TASK_ARGUMENTS if name in properties}
        if not bound:
            return tool
        parameters = {**tool.parameters, "properties": {k: v for k, v in properties.items() if k not in bound}}
        required = [name for name in tool.parameters.get("required", []) if name not in bound]
        if required:
            parameters["required"] = required
        else:
            parameters.pop("required", None)
        return Tool(tool.name, tool.description, parameters, functools.partial(tool.function, **bound))

    def _plan(self, plan: Plan | str) -> Plan:
        return plan if isinstance(plan, Plan) else self.sct.parse_plan(plan, self.task)

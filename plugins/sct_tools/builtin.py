"""The agent tools: planning, validation, exploration of a task, and perception / robot backends
(built by the plugin's ``sct_register_tools`` when the tools are first asked for)."""

from __future__ import annotations

from typing import Any

from sct_sdk.agent import applicable_steps, with_state
from sct_sdk.host import Sct
from sct_sdk.model import Domain, Parameter, Plan, Task
from sct_sdk.tools import Tool

from .states import STATE_HELP, read_state, state_json


def _task(sct: Sct, domain: str, problem: str) -> Task:
    parsed = sct.parse_domain(domain, "domain.pddl")
    return Task(parsed, sct.parse_problem(problem, parsed, "problem.pddl"))


def _state_task(sct: Sct, domain: str, problem: str, state: list[list[str]] | str | None) -> Task:
    task = _task(sct, domain, problem)
    return task if state is None else with_state(task, read_state(state, task))


def _plan(sct: Sct, task: Task, actions: list[str]) -> Plan:
    return sct.parse_plan("\n".join(actions), task)


def solve_tool(sct: Sct) -> Tool:
    """A tool that plans: PDDL in, plan (IPC syntax) out."""

    def solve_pddl(domain: str, problem: str, planner: str = "gbfs", optimal: bool = False,
                   timeout_s: float = 30.0) -> dict[str, Any]:
        """Find a plan for a PDDL planning problem with one of sct's planners.

        Args:
            domain: The PDDL domain, as text.
            problem: The PDDL problem, as text.
            planner: The planner's name (gbfs, astar, fast-downward, ... as installed).
            optimal: Require a plan of minimal cost.
            timeout_s: Time limit in seconds.
        """
        result = sct.solve(_task(sct, domain, problem), planner, optimal=optimal, timeout_s=timeout_s)
        plan = [str(s) for s in result.plan] if result.plan is not None else None
        return {"status": result.status.value, "plan": plan, "cost": result.cost, "message": result.message}

    return Tool.from_function(solve_pddl)


def validate_tool(sct: Sct) -> Tool:
    """A tool that checks a plan and says which step fails and why."""

    def validate_plan(domain: str, problem: str, plan: str) -> dict[str, Any]:
        """Validate a plan for a PDDL problem: reports the first invalid step with the unsatisfied preconditions, the goals still missing, and the progress score.

        Args:
            domain: The PDDL domain, as text.
            problem: The PDDL problem, as text.
            plan: The plan: IPC lines, list format, or <FINAL>...</FINAL>.
        """
        task = _task(sct, domain, problem)
        return sct.validate(task, sct.parse_plan(plan, task)).to_dict()

    return Tool.from_function(validate_plan)


def applicable_tool(sct: Sct) -> Tool:
    """A tool that lists the ground actions applicable in a state."""

    def applicable_actions(domain: str, problem: str, state: list[list[str]] | str | None = None) -> dict[str, Any]:
        """List the ground actions applicable in a state of a PDDL problem, in IPC syntax.

        Args:
            domain: The PDDL domain, as text.
            problem: The PDDL problem, as text.
            state: {state}
        """
        return {"actions": [str(step) for step in applicable_steps(_state_task(sct, domain, problem, state))]}

    applicable_actions.__doc__ = applicable_actions.__doc__.replace("{state}", STATE_HELP)
    return Tool.from_function(applicable_actions)


def simulate_tool(sct: Sct) -> Tool:
    """A tool that runs actions and returns every state reached and the first failure."""

    def simulate(domain: str, problem: str, actions: list[str],
                 state: list[list[str]] | str | None = None) -> dict[str, Any]:
        """Apply actions one after another: the state after each applied action, the first action that cannot be applied (its index, the action and the unsatisfied preconditions) and whether the goal holds at the end.

        Args:
            domain: The PDDL domain, as text.
            problem: The PDDL problem, as text.
            actions: The actions in order, each in IPC syntax such as "(pick-up a)".
            state: {state}
        """
        task = _state_task(sct, domain, problem, state)
        result = sct.validate(task, _plan(sct, task, actions))
        return {
            "states": [state_json(s) for s in result.states[1:]],
            "first_failure": result.first_failure.to_dict() if result.first_failure else None,
            "goal_reached": result.goal_reached,
            "missing_goals": list(result.missing_goals),
        }

    simulate.__doc__ = simulate.__doc__.replace("{state}", STATE_HELP)
    return Tool.from_function(simulate)


def describe_tool(sct: Sct) -> Tool:
    """A tool that turns a PDDL domain into JSON."""

    def describe_domain(domain: str) -> dict[str, Any]:
        """Describe a PDDL domain as JSON: its types, predicates (with arity and parameter types) and actions (with parameters, preconditions and effects).

        Args:
            domain: The PDDL domain, as text.
        """
        return domain_json(sct.parse_domain(domain, "domain.pddl"))

    return Tool.from_function(describe_domain)


def domain_json(domain: Domain) -> dict[str, Any]:
    """The JSON form of a parsed domain."""

    def params(parameters: tuple[Parameter, ...]) -> list[dict[str, Any]]:
        return [{"name": p.name, "type": p.type if isinstance(p.type, str) else list(p.type)} for p in parameters]

    def action(a) -> dict[str, Any]:
        out = {"name": a.name, "parameters": params(a.parameters), "precondition": a.precondition.literals(),
               "add": [str(x) for x in a.add], "delete": [str(x) for x in a.delete]}
        if a.conditional:  # ADL: forall/when effects, in PDDL syntax
            out["conditional"] = [str(e) for e in a.conditional]
        return out

    out = {
        "name": domain.name,
        "requirements": list(domain.requirements),
        "types": dict(domain.types),
        "constants": dict(domain.constants),
        "predicates": [{"name": p.name, "arity": p.arity, "parameters": params(p.parameters)}
                       for p in domain.predicates.values()],
        "actions": [action(a) for a in domain.actions.values()],
    }
    if domain.axioms:  # ADL: the (:derived ...) rules, in PDDL syntax
        out["derived"] = [str(a) for a in domain.axioms]
    return out


def perceive_tool(sct: Sct) -> Tool:
    """A tool that reads a scene's state through a perception backend."""
    names = sct.perception_backends.names()
    default = "rule" if "rule" in names else names[0]

    def perceive_scene(domain: str, problem: str, backend: str = default,
                       options: dict[str, Any] | None = None) -> dict[str, Any]:
        """Read the current state of the scene with a perception backend.

        Args:
            domain: The PDDL domain, as text.
            problem: The PDDL problem naming the scene's objects, as text.
            backend: The perception backend: {names}.
            options: The backend's options, e.g. {"model": "openai/gpt-4o", "image": "/path/view.png"} for vlm.
        """
        backend_ = sct.perception_backends.get(backend)
        return {"state": state_json(backend_.perceive(_task(sct, domain, problem), **(options or {})))}

    perceive_scene.__doc__ = perceive_scene.__doc__.replace("{names}", ", ".join(names))
    return Tool.from_function(perceive_scene)


def execute_tool(sct: Sct) -> Tool:
    """A tool that has a robot backend execute a plan."""
    names = sct.robot_backends.names()

    def execute_plan(domain: str, problem: str, actions: list[str], backend: str = names[0]) -> dict[str, Any]:
        """Execute a plan on a robot: the backend runs the skill of each action in order.

        Args:
            domain: The PDDL domain, as text.
            problem: The PDDL problem, as text.
            actions: The actions in order, each in IPC syntax such as "(pick-up a)".
            backend: The robot backend: {names}.
        """
        task = _task(sct, domain, problem)
        return sct.robot_backends.get(backend).execute(task, _plan(sct, task, actions)).to_dict()

    execute_plan.__doc__ = execute_plan.__doc__.replace("{names}", ", ".join(names))
    return Tool.from_function(execute_plan)

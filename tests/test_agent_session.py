"""``sct_sdk.agent.PlannerSession``: one task on one ``Sct``, typed operations and task-bound tools."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from sct_sdk import Atom, Plan, SearchResult, SolveStatus, Step, hookimpl
from sct_sdk.agent import PlannerSession
from sct_sdk.errors import UnknownComponentError
from sct_sdk.grounding import SuccessorGenerator, compile_task

from .test_agent_tools import DOMAIN, PROBLEM, own_sct


class DepthFirst:
    """A planner only one of the two ``Sct`` instances below has: depth-first search."""

    name = "dfs"

    def solve(self, task, options):
        compiled = compile_task(task)
        successors = SuccessorGenerator(compiled)
        stack, seen = [(compiled.init, ())], {compiled.init}
        while stack:
            state, path = stack.pop()
            if compiled.is_goal(state):
                return SearchResult(SolveStatus.SOLVED, self.name, Plan(tuple(compiled.steps[o] for o in path)))
            for op in successors.applicable(state):
                nxt = compiled.apply(op, state)
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append((nxt, (*path, op)))
        return SearchResult(SolveStatus.UNSOLVABLE, self.name)


class DepthFirstPlugin:
    @hookimpl
    def sct_register_planners(self, register):
        register(DepthFirst())


@pytest.fixture(scope="module")
def plain() -> PlannerSession:
    return PlannerSession(own_sct(), DOMAIN, PROBLEM)


@pytest.fixture(scope="module")
def extended() -> PlannerSession:
    return PlannerSession(own_sct(DepthFirstPlugin()), DOMAIN, PROBLEM)


def test_two_sessions_on_two_instances_see_their_own_plugins(plain, extended):
    found = extended.solve("dfs")
    assert found.planner == "dfs" and extended.validate(found.plan).success
    with pytest.raises(UnknownComponentError, match="dfs"):
        plain.solve("dfs")
    assert extended.call("solve_pddl", {"planner": "dfs"}).value["status"] == "solved"
    assert plain.call("solve_pddl", '{"planner": "dfs"}').error.kind == "unknown-component"


def test_solve_and_validate_return_typed_results(plain):
    result = plain.solve(optimal=True, timeout_s=30)
    assert isinstance(result, SearchResult) and len(result.plan) == 6
    verdict = plain.validate("\n".join(str(step) for step in result.plan))
    assert verdict.success and verdict.steps == 6


def test_applicable_and_simulate_from_the_initial_or_a_given_state(plain):
    assert plain.applicable() == [Step("pick-up", ("a",)), Step("pick-up", ("d",)), Step("unstack", ("c", "b"))]
    holding = frozenset({Atom("holding", ("c",)), Atom("clear", ("a",)), Atom("ontable", ("a",))})
    assert sorted(map(str, plain.applicable(holding))) == ["(put-down c)", "(stack c a)"]
    run = plain.simulate("(unstack c b)\n(stack c a)\n(pick-up a)")
    assert run.executed == 2 and run.first_failure.index == 2
    assert Atom("on", ("c", "a")) in run.states[2]
    assert plain.simulate(Plan.of([["put-down", "c"]]), holding).valid


def test_task_bound_tools_drop_the_task_arguments(plain):
    tools = {tool.name: tool for tool in plain.tools()}
    assert {"solve_pddl", "validate_plan", "applicable_actions", "simulate", "describe_domain"} <= set(tools)
    for tool in tools.values():
        assert not {"domain", "problem"} & set(tool.parameters["properties"])
    assert tools["validate_plan"].parameters["required"] == ["plan"]
    assert "required" not in tools["describe_domain"].parameters
    assert tools["validate_plan"](plan="(pick-up b)")["first_failure"]["unsatisfied"] == ["(clear b)"]
    assert tools["describe_domain"]()["name"] == "blocks"


def test_call_never_raises(plain):
    assert plain.call("applicable_actions", None).value == {"actions": ["(pick-up a)", "(pick-up d)", "(unstack c b)"]}
    assert plain.call("validate_plan", {"plan": "(pick-up b)", "domain": DOMAIN}).error.kind == "bad-arguments"
    missing = plain.call("plan_it", "{}")
    assert missing.error.kind == "unknown-tool" and "validate_plan" in missing.error.message
    assert json.loads(missing.text())["error"]["kind"] == "unknown-tool"


def test_a_session_from_parsed_objects_writes_the_texts_its_tools_need():
    sct = own_sct()
    task = PlannerSession(sct, DOMAIN, PROBLEM).task
    session = PlannerSession(sct, task.domain, task.problem)
    assert session.call("simulate", {"actions": ["(pick-up a)"]}).value["first_failure"] is None
    assert session.solve().solved


def test_the_agents_page_runs_as_written():
    """docs/agents.md: its ``python`` blocks run in order in one namespace (litellm mocks the model)."""
    pytest.importorskip("litellm")
    text = (Path(__file__).resolve().parents[1] / "docs" / "agents.md").read_text()
    blocks = re.findall(r"^```python\n(.*?)^```\s*$", text, re.MULTILINE | re.DOTALL)
    assert len(blocks) == 6
    namespace: dict = {}
    for number, block in enumerate(blocks, 1):
        exec(compile(block, f"docs/agents.md block {number}", "exec"), namespace)  # noqa: S102
    assert namespace["outcome"].ok and namespace["run"].stopped == "answer"

"""The built-in agent tools solve and validate through the registered plugins."""

from __future__ import annotations

import json
import re

import pytest

from sct_sdk import Atom, Sct, create_plugin_manager, hookimpl
from sct_sdk.components import ExecutionReport

from .conftest import IPC_CORPUS

DOMAIN = (IPC_CORPUS / "blocks/domain.pddl").read_text()
PROBLEM = (IPC_CORPUS / "blocks/probBLOCKS-4-2.pddl").read_text()


def test_solve_tool_returns_a_plan_the_validate_tool_accepts(sct):
    solved = sct.tools.get("solve_pddl")(domain=DOMAIN, problem=PROBLEM, optimal=True)
    assert solved["status"] == "solved" and len(solved["plan"]) == 6
    verdict = json.loads(sct.tools.get("validate_plan").call_json(
        json.dumps({"domain": DOMAIN, "problem": PROBLEM, "plan": "\n".join(solved["plan"])})))
    assert verdict["success"] is True


def test_validate_tool_names_the_failing_step(sct):
    verdict = sct.tools.get("validate_plan")(domain=DOMAIN, problem=PROBLEM, plan="(pick-up b)")
    assert verdict["success"] is False
    assert verdict["first_failure"]["index"] == 0
    assert verdict["first_failure"]["unsatisfied"] == ["(clear b)"]


def test_tool_schemas_are_valid_openai_functions(sct):
    for tool in sct.tools:
        schema = tool.openai_schema()
        assert schema["type"] == "function"
        params = schema["function"]["parameters"]
        assert set(params["required"]) <= set(params["properties"])


def call(sct, name: str, **arguments) -> dict:
    result = sct.tools.get(name).invoke(arguments)
    assert result.ok, result.error
    return result.value


def test_every_built_in_tool_gives_transformers_its_schema(sct):
    get_json_schema = pytest.importorskip("transformers.utils").get_json_schema
    names = set()
    for tool in sct.tools:
        names.add(tool.name)
        assert get_json_schema(tool.as_function()) == tool.openai_schema()
    assert {"solve_pddl", "validate_plan", "applicable_actions", "simulate", "describe_domain"} <= names


def test_applicable_actions_in_the_initial_state(sct):
    # 4-2: c on b, a and d on the table, all clear but b
    assert call(sct, "applicable_actions", domain=DOMAIN, problem=PROBLEM) == {
        "actions": ["(pick-up a)", "(pick-up d)", "(unstack c b)"]}


@pytest.mark.parametrize("state", [
    [["holding", "C"], ["clear", "a"], ["ontable", "a"], ["clear", "b"], ["ontable", "b"]],
    "[[holding, c], [clear, a], [ontable, a], [clear, b], [ontable, b]]",
    "(holding c) (clear a)\n(ontable a) (clear b) (ontable b)",
], ids=["json-lists", "list-format", "pddl-atoms"])
def test_applicable_actions_in_a_given_state(sct, state):
    assert sorted(call(sct, "applicable_actions", domain=DOMAIN, problem=PROBLEM, state=state)["actions"]) == [
        "(put-down c)", "(stack c a)", "(stack c b)"]


def test_simulate_returns_each_state_and_the_first_failure(sct):
    out = call(sct, "simulate", domain=DOMAIN, problem=PROBLEM,
               actions=["(unstack c b)", "(put-down c)", "(pick-up b)", "(stack b a)", "(stack c b)"])
    assert len(out["states"]) == 4
    assert ["holding", "c"] in out["states"][0] and ["handempty"] not in out["states"][0]
    assert ["on", "b", "a"] in out["states"][3]
    assert out["first_failure"]["index"] == 4 and out["first_failure"]["action"] == "(stack c b)"
    assert out["first_failure"]["unsatisfied"] == ["(holding c)"]
    assert out["goal_reached"] is False


def test_simulate_from_a_given_state_reaches_the_goal(sct):
    state = "(on b c) (on c d) (ontable d) (clear b) (holding a)"
    out = call(sct, "simulate", domain=DOMAIN, problem=PROBLEM, state=state, actions=["(stack a b)"])
    assert out["first_failure"] is None and out["goal_reached"] is True and out["missing_goals"] == []
    assert out["states"] == [[["clear", "a"], ["handempty"], ["on", "a", "b"], ["on", "b", "c"], ["on", "c", "d"],
                              ["ontable", "d"]]]


def test_describe_domain(sct):
    out = call(sct, "describe_domain", domain=DOMAIN)
    assert out["name"] == "blocks"
    assert {"name": "on", "arity": 2, "parameters": [{"name": "?x", "type": "object"}, {"name": "?y", "type": "object"}]} \
        in out["predicates"]
    stack = next(a for a in out["actions"] if a["name"] == "stack")
    assert [p["name"] for p in stack["parameters"]] == ["?x", "?y"]
    assert sorted(stack["precondition"]) == ["(clear ?y)", "(holding ?x)"]
    assert sorted(stack["add"]) == ["(clear ?x)", "(handempty)", "(on ?x ?y)"]
    assert sorted(stack["delete"]) == ["(clear ?y)", "(holding ?x)"]


# --- structured errors through the built-in tools ---------------------------------------------------
def error(sct, name: str, **arguments):
    result = sct.tools.get(name).invoke(arguments)
    assert not result.ok
    return result.error


def test_a_pddl_error_keeps_file_line_and_column(sct):
    broken = DOMAIN.replace("(:action pick-up", "(:action pick-up (", 1)
    assert broken != DOMAIN
    err = error(sct, "describe_domain", domain=broken)
    assert err.kind == "pddl" and re.fullmatch(r"domain\.pddl:\d+:\d+", err.where), err
    broken = re.sub(r"\(:init", "(:init (ontable zz)", PROBLEM, count=1, flags=re.IGNORECASE)
    assert broken != PROBLEM
    err = error(sct, "applicable_actions", domain=DOMAIN, problem=broken)
    assert err.kind == "pddl" and re.fullmatch(r"problem\.pddl:\d+:\d+", err.where), err


@pytest.mark.parametrize("name, arguments, message", [
    ("validate_plan", {"plan": "(pick-up a"}, "line 1"),
    ("simulate", {"actions": ["(pick-up a)", "pick-up b"]}, "line 2"),
    ("applicable_actions", {"state": "(clear a) ontable"}, "expected PDDL atoms"),
    ("applicable_actions", {"state": [["clear", "q"]]}, "unknown object 'q'"),
    ("applicable_actions", {"state": [["clean", "a"]]}, "unknown predicate 'clean'"),
    ("applicable_actions", {"state": "(on a)"}, "'on' takes 2"),
])
def test_unreadable_plans_and_states_are_plan_format_errors(sct, name, arguments, message):
    err = error(sct, name, domain=DOMAIN, problem=PROBLEM, **arguments)
    assert err.kind == "plan-format" and message in err.message, err


def test_an_unknown_planner_is_an_unknown_component(sct):
    err = error(sct, "solve_pddl", domain=DOMAIN, problem=PROBLEM, planner="magic")
    assert err.kind == "unknown-component" and "gbfs" in err.message


def test_schema_failures_are_bad_arguments(sct):
    err = error(sct, "simulate", domain=DOMAIN, problem=PROBLEM, actions="(pick-up a)")
    assert (err.kind, err.where) == ("bad-arguments", "$.actions")


# --- perception and robot backends -------------------------------------------------------------------
class Camera:
    name = "camera"

    def perceive(self, task, **options):
        return frozenset(Atom(p, tuple(a)) for p, *a in [["clear", "a"], ["ontable", "a"], ["handempty"]])


class Arm:
    name = "arm"

    def execute(self, task, plan, **options):
        return ExecutionReport(completed=len(plan), total=len(plan), ok=True, message="done", data={"task": task.problem.name})


class Backends:
    @hookimpl
    def sct_register_perception_backends(self, sct, register):
        register(Camera())

    @hookimpl
    def sct_register_robot_backends(self, sct, register):
        register(Arm())


def own_sct(*extra) -> Sct:
    import sct_pddl.plugin
    import sct_search.plugin
    import sct_tools.plugin
    import sct_validator.plugin

    plugins = [sct_pddl.plugin, sct_search.plugin, sct_validator.plugin, sct_tools.plugin, *extra]
    return Sct(create_plugin_manager(load_entrypoints=False, plugins=plugins))


def test_backend_tools_exist_only_with_a_backend():
    assert not {"perceive_scene", "execute_plan"} & set(own_sct().tools.names())
    assert {"perceive_scene", "execute_plan"} <= set(own_sct(Backends()).tools.names())


def test_backend_tools_call_the_backend_by_name():
    sct = own_sct(Backends())
    assert call(sct, "perceive_scene", domain=DOMAIN, problem=PROBLEM) == {
        "state": [["clear", "a"], ["handempty"], ["ontable", "a"]]}
    report = call(sct, "execute_plan", domain=DOMAIN, problem=PROBLEM, actions=["(pick-up a)"], backend="arm")
    assert report == {"completed": 1, "total": 1, "ok": True, "message": "done", "data": {"task": "blocks-4-2"}}
    assert error(sct, "perceive_scene", domain=DOMAIN, problem=PROBLEM, backend="lidar").kind == "unknown-component"

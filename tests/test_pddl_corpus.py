"""The PDDL front end on the IPC conformance corpus: every problem parses, costs are kept,
and writing then parsing again gives the same task."""

from __future__ import annotations

import json

import pytest

from sct_pddl import parse_domain, parse_problem, write_domain, write_problem
from sct_sdk import Atom
from sct_sdk.model import Task


@pytest.fixture(scope="module")
def corpus_tasks(ipc_corpus) -> dict[str, Task]:
    """Every corpus problem parsed (with the tarski check), keyed by problem path."""
    domains = {}
    tasks = {}
    for entry in json.loads((ipc_corpus / "manifest.json").read_text()):
        path = entry["domain"]
        if path not in domains:
            domains[path] = parse_domain((ipc_corpus / path).read_bytes(), path)
        domain = domains[path]
        tasks[entry["problem"]] = Task(domain, parse_problem((ipc_corpus / entry["problem"]).read_bytes(), domain, entry["problem"]))
    return tasks


def test_all_114_corpus_problems_parse(corpus_tasks):
    assert len(corpus_tasks) == 114
    assert all(t.problem.goal for t in corpus_tasks.values())


def assert_round_trip(tasks: dict[str, Task]) -> None:
    """Writing each task's domain and problem and reading them back gives the same model."""
    for path, task in tasks.items():
        domain = parse_domain(write_domain(task.domain), "written-domain.pddl", check_with_tarski=False)
        assert domain == task.domain, path
        problem = parse_problem(write_problem(task.problem, domain), domain, "written-problem.pddl", check_with_tarski=False)
        assert problem == task.problem, path


def test_write_then_parse_gives_the_same_task(corpus_tasks):
    assert_round_trip(corpus_tasks)


def test_constant_action_costs_and_metric_are_kept(corpus_tasks):
    task = corpus_tasks["barman-sat11-strips/pfile06-021.pddl"]
    costs = {a.name: a.cost for a in task.domain.actions.values()}
    assert costs["fill-shot"] == costs["refill-shot"] == 10.0
    assert costs["grasp"] == costs["shake"] == 1.0
    assert len(costs) == 12 and all(isinstance(c, float) for c in costs.values())
    assert task.problem.metric == ("minimize", "(total-cost)")
    assert task.problem.function_values[Atom("total-cost")] == 0.0
    assert ":action-costs" in task.domain.requirements


def test_function_term_costs_and_their_values_are_kept(corpus_tasks):
    task = corpus_tasks["elevators-sat08-strips/p01.pddl"]
    move = task.domain.actions["move-up-slow"]
    assert move.cost == Atom("travel-slow", ("?f1", "?f2"))
    assert task.domain.functions["travel-slow"].arity == 2
    values = task.problem.function_values
    assert values[Atom("travel-slow", ("n0", "n1"))] == 6.0
    assert task.domain.has_action_costs


def test_either_types_and_a_type_declared_twice(corpus_tasks):
    domain = corpus_tasks["storage/p01.pddl"].domain
    assert domain.types["area"] == "surface"  # declared '- object' first, then '- surface'
    assert domain.predicates["in"].parameters[0].type == ("storearea", "crate")


def test_a_type_that_shares_its_name_with_an_object(corpus_tasks):
    task = corpus_tasks["tidybot-sat11-strips/p04.pddl"]
    assert "cart" in task.domain.types and task.problem.objects["cart"] == "cart"

"""The example third-party plugin (docs/example-plugin): installed for real, found through its entry
point, and correct as a planner (shortest plans, checked against pyperplan's BFS and VAL)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from dataclasses import replace
from pathlib import Path

import pytest

from sct_sdk import Plan, Sct, SolveStatus, Task, create_plugin_manager
from sct_sdk.errors import PlanFormatError, SctError

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "docs" / "example-plugin"
GUIDE = ROOT / "docs" / "plugin-guide.md"
VERSION = tomllib.loads((EXAMPLE / "pyproject.toml").read_text())["project"]["version"]
SCT_BIN = Path(sys.executable).with_name("sct")


@pytest.fixture(scope="session")
def blocks(ipc_corpus) -> Path:
    return ipc_corpus / "blocks"


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """A directory holding the example plugin installed by pip (built from a copy of its source)."""
    tmp = tmp_path_factory.mktemp("example")
    source = shutil.copytree(EXAMPLE, tmp / "src")  # the build writes egg-info next to the source
    target = tmp / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
         "--disable-pip-version-check", "--no-index", "--target", str(target), str(source)],
        check=True, capture_output=True, text=True, timeout=300,
    )
    return target


def site_env(site: Path) -> dict[str, str]:
    """The environment of a fresh process that sees the installed plugin (and no SCT_* settings)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("SCT_")}
    env["PYTHONPATH"] = str(site)
    return env


def run_python(site: Path, code: str, *args: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter that sees the installed example plugin."""
    return subprocess.run([sys.executable, "-c", code, *args], env=site_env(site), capture_output=True, text=True,
                          timeout=300)


def run_sct(site: Path, *args: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """Run the ``sct`` CLI in a process that sees the installed example plugin."""
    return subprocess.run([str(SCT_BIN), *args], env={**site_env(site), **(env or {})}, capture_output=True,
                          text=True, timeout=300)


def val_verdict(domain: Path, problem: Path, plan: Plan, tmp_path: Path) -> bool:
    """The reference validator's verdict on ``plan``."""
    plan_file = tmp_path / "plan.ipc"
    plan_file.write_text("".join(f"{step}\n" for step in plan))
    validate = Path(sys.executable).with_name("validate.py")
    out = subprocess.run([sys.executable, str(validate), str(domain), str(problem), str(plan_file)],
                         capture_output=True, text=True, timeout=120)
    return "Plan valid" in out.stdout


def pyperplan_bfs_length(domain: Path, problem: Path) -> int:
    """The length of the plan pyperplan's breadth-first search finds (a shortest plan)."""
    from pyperplan import planner

    return len(planner.search_plan(str(domain), str(problem), planner.SEARCHES["bfs"], None))


# --- installed as a distribution -------------------------------------------------------------

def test_installed_plugin_is_listed_with_version_and_hooks(site):
    out = run_sct(site, "plugins", "--json")
    assert out.returncode == 0, out.stderr
    records = {r["name"]: r for r in json.loads(out.stdout)}
    assert records["example"] == {
        "name": "example",
        "version": VERSION,
        "distribution": "sct-example",
        "hooks": ["sct_parse_plan", "sct_register_commands", "sct_register_cot_writers", "sct_register_planners"],
    }
    assert {"pddl", "search", "validator", "fast-downward"} <= set(records)


def test_block_list_keeps_the_installed_plugin_out(site):
    out = run_sct(site, "plugins", "--json", env={"SCT_DISABLE_PLUGINS": "example"})
    assert out.returncode == 0, out.stderr
    assert "example" not in {r["name"] for r in json.loads(out.stdout)}
    assert run_sct(site, "bfs", "--help", env={"SCT_DISABLE_PLUGINS": "example"}).returncode == 2


SOLVE = """
import json, sys
from sct_sdk import Sct
sct = Sct()
task = sct.load_task(sys.argv[1], sys.argv[2])
result = sct.solve(task, planner="breadth-first")
from sct_example.json_plan import write_json_plan
text = write_json_plan(result.plan)
assert sct.parse_plan(text, task) == result.plan
print(json.dumps({"status": result.status.value, "cost": result.cost, "plan": json.loads(text)["plan"]}))
"""


@pytest.mark.parametrize("problem", ["probBLOCKS-4-1.pddl", "probBLOCKS-4-2.pddl", "probBLOCKS-5-2.pddl"])
def test_installed_planner_finds_a_shortest_valid_plan(site, blocks, problem, tmp_path):
    out = run_python(site, SOLVE, str(blocks / "domain.pddl"), str(blocks / problem))
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    plan = Plan.of(result["plan"])
    assert result["status"] == "solved"
    assert len(plan) == pyperplan_bfs_length(blocks / "domain.pddl", blocks / problem)
    assert result["cost"] == len(plan)
    assert val_verdict(blocks / "domain.pddl", blocks / problem, plan, tmp_path)


def test_bfs_command_prints_an_ipc_plan(site, blocks, tmp_path):
    domain, problem = blocks / "domain.pddl", blocks / "probBLOCKS-4-2.pddl"
    out = run_sct(site, "bfs", str(domain), str(problem))
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert re.fullmatch(r"; cost = 6 \(6 steps, \d+ expansions\)", lines[-1]), lines[-1]
    plan = Plan.of(line.strip("()").split() for line in lines[:-1])
    assert val_verdict(domain, problem, plan, tmp_path)


def test_bfs_command_json_and_exit_statuses(site, blocks, ipc_corpus, tmp_path):
    domain, problem = blocks / "domain.pddl", blocks / "probBLOCKS-4-2.pddl"
    out = run_sct(site, "bfs", str(domain), str(problem), "--json")
    assert out.returncode == 0, out.stderr
    assert len(json.loads(out.stdout)["plan"]) == 6
    unsolvable = tmp_path / "unsolvable.pddl"
    unsolvable.write_text(problem.read_text().replace("(:goal (AND", "(:goal (AND (ON A A)"))
    out = run_sct(site, "bfs", str(domain), str(unsolvable))
    assert (out.returncode, out.stdout) == (1, "")
    assert out.stderr.startswith("bfs: unsolvable after ")
    freecell = ipc_corpus / "freecell"
    out = run_sct(site, "bfs", "--timeout", "0.1", str(freecell / "domain.pddl"), str(freecell / "probfreecell-2-1.pddl"))
    assert (out.returncode, out.stdout) == (3, "")
    assert out.stderr.startswith("bfs: timeout after ")


@pytest.fixture()
def with_example(monkeypatch) -> Sct:
    """The installed plugins and the example package from its source tree (a module a fresh
    worker registers when ``BuildConfig.plugins`` names it)."""
    monkeypatch.syspath_prepend(str(EXAMPLE))
    import sct_example.plugin

    return Sct(create_plugin_manager(plugins=[sct_example.plugin]))


def read_rows(folder: Path) -> list[dict]:
    return [json.loads(line) for split in ("train", "held_out") if (folder / f"{split}.jsonl").exists()
            for line in (folder / f"{split}.jsonl").read_text().splitlines()]


def assert_countdown_rows(sct: Sct, rows: list[dict]) -> None:
    """Every row's assistant turn is what the ``countdown`` writer writes for its task and plan."""
    from sct_example.countdown import CountdownCotWriter

    writer = CountdownCotWriter(sct)
    domain = sct.domain_sources.get("blocksworld").load_domain()
    assert rows
    for row in rows:
        task = Task(domain, sct.parse_problem(row["problem_pddl"], domain))
        text = writer.write(task, sct.parse_plan(row["plan"], task))
        assert row["cot"] == "countdown" and row["messages"][-1] == {"role": "assistant", "content": text}
        assert "\n0 goals left\n<FINAL>" in text


def test_installed_cot_writer_builds_data_with_sct_data_build(site, with_example, tmp_path):
    out = run_sct(site, "data", "build", "--domain", "blocksworld", "--n", "3", "--max-length", "6", "--cot",
                  "countdown", "--workers", "1", "--no-plot", "--out", str(tmp_path / "data"))
    assert out.returncode == 0, out.stderr
    assert_countdown_rows(with_example, read_rows(tmp_path / "data"))
    refused = run_sct(site, "data", "build", "--cot", "count-up", "--out", str(tmp_path / "refused"))
    assert refused.returncode == 2
    assert refused.stderr == ("error: unknown CoT writer 'count-up' (available: compact, countdown, llm, symbol-only, "
                              "symbolic, none, tool-critique)\n")


def test_run_config_takes_the_cot_writer_and_its_data_stage_uses_it(with_example, tmp_path):
    from sct_run.config import load_run_config
    from sct_run.pipeline import Pipeline

    data = {"cot": "countdown", "n": 3, "held_out": 0.25, "workers": 1, "extra": []}
    run = Pipeline(with_example, load_run_config(None, {"data": data, "eval": {"n": 1}}), tmp_path / "run")
    assert [arm.cot for arm in run.arms] == ["countdown"]
    assert_countdown_rows(with_example, read_rows(Path(run._data(run._domain(), "countdown", True).folder)))
    arms = {"arms": [{"label": "countdown", "cot": "countdown"}, {"label": "plan"}], "data": {"cot": "none"}}
    assert [arm.cot for arm in Pipeline(with_example, load_run_config(None, arms), tmp_path / "arms").arms] == [
        "countdown", "none"]


class SpawnExecutor:
    """One worker process started afresh (as where ``fork`` is missing, or a Ray task): it has the
    installed plugins and ``BuildConfig.plugins`` only."""

    workers = 1

    def __init__(self):
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        self.pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"))

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def shutdown(self) -> None:
        self.pool.shutdown(wait=True, cancel_futures=True)


def test_fresh_workers_find_the_cot_writer_of_build_config_plugins(with_example, tmp_path):
    from sct_data import BuildConfig, DatasetBuilder, single_domain_mix

    mix = replace(single_domain_mix(with_example, domain="blocksworld", n=3, max_length=6), exclude=())
    runner = SpawnExecutor()
    try:
        with pytest.raises(SctError, match=r"^unknown CoT writer 'countdown' \(available: compact, llm, symbol-only, "
                                           r"symbolic, none, tool-critique\)$"):  # the worker's plugins lack it
            DatasetBuilder(with_example, BuildConfig(mix=mix, cot="countdown"), tmp_path / "a", runner).build()
        config = BuildConfig(mix=mix, cot="countdown", plugins=("sct_example.plugin",))
        rows = DatasetBuilder(with_example, config, tmp_path / "b", runner).build().rows
    finally:
        runner.shutdown()
    assert_countdown_rows(with_example, rows)


# --- the plugin's modules, in this process --------------------------------------------------


@pytest.fixture()
def example(monkeypatch):
    """The example package importable from its source tree, and an Sct with only it and pddl."""
    monkeypatch.syspath_prepend(str(EXAMPLE))
    import sct_example.plugin
    import sct_pddl.plugin

    return Sct(create_plugin_manager(load_entrypoints=False, plugins=[sct_pddl.plugin, sct_example.plugin]))


def test_trace_lists_the_alternatives_of_each_step(example, blocks):
    task = example.load_task(blocks / "domain.pddl", blocks / "probBLOCKS-4-2.pddl")
    result = example.solve(task, planner="breadth-first", trace=True)
    assert [str(s) for s in result.plan] == [
        "(unstack c b)", "(stack c d)", "(pick-up b)", "(stack b c)", "(pick-up a)", "(stack a b)"]
    assert result.trace.steps[0].state == task.problem.init
    assert [sorted(map(str, s.alternatives)) for s in result.trace.steps] == [
        ["(pick-up a)", "(pick-up d)"],
        ["(put-down c)", "(stack c a)", "(stack c b)"],
        ["(pick-up a)", "(unstack c d)"],
        ["(put-down b)", "(stack b a)"],
        ["(unstack b c)"],
        ["(put-down a)"],
    ]
    assert set(task.problem.goal.positive) <= result.trace.final_state


def test_statics_of_parameterless_actions_are_respected(example, ipc_corpus, tmp_path):
    """movie's ``rewind-movie-2`` needs a static fact that is false: it must never be planned."""
    movie = ipc_corpus / "movie"
    result = example.solve(example.load_task(movie / "domain.pddl", movie / "prob01.pddl"), planner="breadth-first")
    assert result.solved
    assert "rewind-movie-2" not in {s.name for s in result.plan}
    assert len(result.plan) == 7
    assert val_verdict(movie / "domain.pddl", movie / "prob01.pddl", result.plan, tmp_path)


def test_timeout_and_unsolvable_statuses(example, blocks, ipc_corpus, tmp_path):
    # reversing a 14-block tower: millions of states lie closer than the goal, BFS cannot finish
    tower = tmp_path / "tower.pddl"
    names = [f"b{i}" for i in range(14)]
    tower.write_text(
        f"(define (problem tower) (:domain blocks) (:objects {' '.join(names)}) (:init (clear b0) (handempty)"
        + "".join(f" (on b{i} b{i + 1})" for i in range(13)) + " (ontable b13))"
        + " (:goal (and" + "".join(f" (on b{i + 1} b{i})" for i in range(13)) + ")))")
    task = example.load_task(blocks / "domain.pddl", tower)
    result = example.solve(task, planner="breadth-first", timeout_s=0.2)
    assert result.status is SolveStatus.TIMEOUT
    assert result.time_s < 1.0
    problem = tmp_path / "p.pddl"
    problem.write_text((blocks / "probBLOCKS-4-2.pddl").read_text().replace("(:goal (AND", "(:goal (AND (ON A A)"))
    result = example.solve(example.load_task(blocks / "domain.pddl", problem), planner="breadth-first")
    assert result.status is SolveStatus.UNSOLVABLE
    assert result.plan is None


ROADS_DOMAIN = """(define (domain roads) (:requirements :strips :typing :action-costs)
  (:types city) (:predicates (at ?c - city) (road ?a ?b - city))
  (:functions (length ?a ?b - city) (total-cost))
  (:action drive :parameters (?a ?b - city) :precondition (and (at ?a) (road ?a ?b))
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) (length ?a ?b)))))"""
ROADS_PROBLEM = """(define (problem detour) (:domain roads) (:objects a b c - city)
  (:init (at a) (road a b) (road a c) (road c b) (= (length a b) 10) (= (length a c) 1) (= (length c b) 1)
         (= (total-cost) 0))
  (:goal (at b)) (:metric minimize (total-cost)))"""


def test_action_costs_shortest_not_cheapest_and_optimal_refused(example):
    domain = example.parse_domain(ROADS_DOMAIN)
    task = Task(domain, example.parse_problem(ROADS_PROBLEM, domain))
    result = example.solve(task, planner="breadth-first")
    assert [str(s) for s in result.plan] == ["(drive a b)"]
    assert result.cost == 10.0
    result = example.solve(task, planner="breadth-first", optimal=True)
    assert result.status is SolveStatus.ERROR
    assert result.message == "breadth-first is optimal only for unit costs; this task has other action costs"


def test_json_plan_reader_claims_only_json_plans(example):
    from sct_example.json_plan import read_json_plan

    text = '{"plan": [["Unstack", "c", "b"], "(stack c d)", {"action": "pick-up", "args": ["b"]}, ["move", 3, 7]]}'
    assert example.parse_plan(text) == Plan.of([("unstack", "c", "b"), ("stack", "c", "d"), ("pick-up", "b"),
                                                ("move", "3", "7")])
    assert read_json_plan("(unstack c b)\n(stack c d)\n") is None
    assert read_json_plan('[["unstack", "c", "b"]]') is None
    with pytest.raises(PlanFormatError, match=r"step 1 is not an action with object arguments: \[\]"):
        read_json_plan('{"plan": [["pick-up", "a"], []]}')
    with pytest.raises(PlanFormatError, match="'plan' must be a list of steps"):
        read_json_plan('{"plan": "pick-up a"}')


# --- the guide shows the example's files verbatim -------------------------------------------

FILE_BLOCK = re.compile(r"<!-- file: (?P<path>[^ ]+) -->\n```[a-z]*\n(?P<body>.*?)```\n", re.S)


def test_guide_shows_every_file_of_the_example_verbatim():
    shown = {m["path"]: m["body"] for m in FILE_BLOCK.finditer(GUIDE.read_text())}
    expected = {"pyproject.toml"} | {f"sct_example/{p.name}" for p in (EXAMPLE / "sct_example").glob("*.py")}
    assert set(shown) == expected
    for path, body in shown.items():
        assert body == (EXAMPLE / path).read_text(), f"docs/plugin-guide.md is out of date for {path}"

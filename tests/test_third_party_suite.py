"""A third-party suite: its own STRIPS domain (a domain source with its text) and task family,
registered through ``sct_register_suites`` by a plugin the core does not know, and used by
``sct suite build``, ``sct eval``, ``sct data build`` and ``sct run`` (installed for real, found
through its entry point), and by the library on an isolated ``Sct`` that never makes the
process-wide one."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import sct_sdk
import sct_sdk.host
from sct_sdk import Sct, create_plugin_manager

SCT_BIN = Path(sys.executable).with_name("sct")

#: the plugin, as its author writes it (docs/hooks.md, ``sct_register_suites``)
PLUGIN = '''
"""lamps: a suite of lamp-switching tasks, with their domain."""

import random
from dataclasses import dataclass

from sct_sdk import Atom, Condition, Plan, Problem, Step, hookimpl
from sct_sdk.suites import CertifiedTask, Suite

DOMAIN = """(define (domain lamps)
  (:requirements :strips)
  (:predicates (lamp ?l) (on ?l) (off ?l))
  (:action switch-on :parameters (?l)
    :precondition (and (lamp ?l) (off ?l)) :effect (and (on ?l) (not (off ?l))))
  (:action switch-off :parameters (?l)
    :precondition (and (lamp ?l) (on ?l)) :effect (and (off ?l) (not (on ?l)))))
"""


class LampsDomain:
    """A domain source with its PDDL text, so that suites over it can be written out."""

    name = "lamps"

    def __init__(self, sct):
        self.sct = sct

    def text(self) -> str:
        return DOMAIN

    def load_domain(self, **options):
        return self.sct.parse_domain(DOMAIN, "lamps.pddl")


@dataclass(frozen=True)
class SwitchFamily:
    """Lamps to switch: each lamp in the wrong state takes one action, so the optimum is their number."""

    name: str = "switch"
    domain_file: str = "lamps.pddl"  # the domain source "lamps"
    min_length: int = 1
    max_length: int = 60
    list_objects: str = "name"

    def draw(self, rng: random.Random, target: int) -> CertifiedTask:
        lamps = [f"lamp{i}" for i in range(target + rng.randint(0, 3))]
        lit = {lamp for lamp in lamps if rng.random() < 0.5}
        wrong = rng.sample(lamps, target)

        def state(lamp, on):
            return Atom("on" if on else "off", (lamp,))

        init = {Atom("lamp", (lamp,)) for lamp in lamps} | {state(lamp, lamp in lit) for lamp in lamps}
        goal = sorted(state(lamp, (lamp in lit) != (lamp in wrong)) for lamp in lamps)
        plan = Plan(tuple(Step("switch-off" if lamp in lit else "switch-on", (lamp,)) for lamp in wrong))
        problem = Problem(name="lamps", domain_name="lamps", objects={lamp: "object" for lamp in lamps},
                          init=frozenset(init), goal=Condition(positive=tuple(goal)))
        return CertifiedTask(self.name, problem, plan, "by-construction")


@hookimpl
def sct_register_domain_sources(sct, register):
    register(LampsDomain(sct))


@hookimpl
def sct_register_suites(register):
    register(Suite("lamps", "Switch lamps on and off", (SwitchFamily(),), default_n=40))
'''

#: a second plugin of the test: a model that answers each task of the suite with its certified plan
ORACLE = '''
import re
import threading

from sct_sdk import Task, hookimpl
from sct_sdk.listformat import format_plan
from sct_sdk.prompts import evaluation_messages

PROBLEM = re.compile(r"### \\*\\*Problem to Solve\\*\\* ###: (.*)")


class Oracle:
    name = "lamps-oracle"

    def __init__(self, sct):
        self.sct, self.plans, self.lock = sct, None, threading.Lock()

    def check(self):
        return {"name": self.name}

    def chat(self, messages, **options):
        with self.lock:
            if self.plans is None:
                domain = self.sct.domain_sources.get("lamps").load_domain()
                self.plans = {}
                for st in self.sct.suites.get("lamps").tasks():
                    asked = evaluation_messages(Task(domain, st.task.problem))[-1]["content"]
                    self.plans[PROBLEM.search(asked).group(1)] = st.task.plan
        text = f"<FINAL>{format_plan(self.plans[PROBLEM.search(messages[-1]['content']).group(1)])}</FINAL>"
        return {"choices": [{"message": {"role": "assistant", "content": text}, "finish_reason": "stop"}],
                "usage": {"prompt_tokens": 50, "completion_tokens": len(text.split())}}


@hookimpl
def sct_register_models(sct, register):
    register(Oracle(sct))
'''


def write_plugins(folder: Path) -> Path:
    """``sct_lamps`` and ``sct_lamps_oracle`` as an installed distribution (entry points of the
    ``sct`` group) in ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "sct_lamps.py").write_text(PLUGIN)
    (folder / "sct_lamps_oracle.py").write_text(ORACLE)
    info = folder / "sct_lamps-0.1.dist-info"
    info.mkdir(exist_ok=True)
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: sct-lamps\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[sct]\nlamps = sct_lamps\nlamps-oracle = sct_lamps_oracle\n")
    return folder


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    return write_plugins(tmp_path_factory.mktemp("lamps") / "site")


def sct_cli(site: Path, *args: str) -> subprocess.CompletedProcess:
    """The ``sct`` CLI in a process that sees the lamps plugins."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("SCT_")}
    env["PYTHONPATH"] = os.pathsep.join([str(site), env.get("PYTHONPATH", "")])
    return subprocess.run([str(SCT_BIN), *args], env=env, capture_output=True, text=True, timeout=600)


def lamps_module(site: Path):
    spec = importlib.util.spec_from_file_location("sct_lamps", site / "sct_lamps.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# --- through the CLI ------------------------------------------------------------------------------

def test_suite_list_and_build(site, tmp_path):
    listed = sct_cli(site, "suite", "list", "--json")
    assert listed.returncode == 0, listed.stderr
    lamps = next(s for s in json.loads(listed.stdout) if s["name"] == "lamps")
    assert lamps["domains"] == ["lamps"] and lamps["families"] == ["switch"]
    built = sct_cli(site, "suite", "build", "lamps", "--n", "8", "--no-plot", "--out", str(tmp_path / "suite"))
    assert built.returncode == 0, built.stderr
    rows = [json.loads(line) for line in (tmp_path / "suite" / "suite.jsonl").read_text().splitlines()]
    assert [r["bucket"] for r in rows] == ["0-10", "10-20", "20-30", "30+"] * 2
    assert (tmp_path / "suite" / "domains" / "lamps.pddl").read_text().startswith("(define (domain lamps)")


def test_eval_runs_on_the_suite_by_name(site, tmp_path):
    out = tmp_path / "eval"
    result = sct_cli(site, "eval", "--model", "lamps-oracle", "--suite", "lamps", "--n", "4", "--no-plot",
                     "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    records = [json.loads(line) for line in (out / "results.jsonl").read_text().splitlines()]
    assert sorted(r["task"] for r in records) == [f"lamps-{i:04d}" for i in range(4)]
    assert all(r["success"] for r in records), records


def test_data_build_draws_the_training_mix_from_the_suite(site, tmp_path):
    out = tmp_path / "data"
    result = sct_cli(site, "data", "build", "--domain", "lamps", "--suite", "lamps", "--n", "10", "--workers", "2",
                     "--cot", "none", "--no-plot", "--out", str(out), "--json")
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["mix"] == "lamps" and summary["rows"] == 11
    rows = [json.loads(line) for line in (out / "train.jsonl").read_text().splitlines()]
    assert {(r["domain"], r["family"], r["certified_by"]) for r in rows} == {("lamps", "switch", "by-construction")}


@pytest.mark.slow  # `sct run` in a child process: torch, a model, an evaluation (about 12 s of CPU)
def test_run_trains_on_the_suite(site, tmp_path):
    out = tmp_path / "run"
    settings = ["domain.name=lamps", "data.suite=lamps", "data.n=12", "data.held_out=0.2", "data.workers=1",
                "base_model.hidden_size=32", "base_model.num_layers=1", "base_model.num_heads=2",
                "base_model.vocab_size=600", "eval.n=2", "eval.max_tokens=40"]
    args = ["run", "--out", str(out), "--recipe", "Prompt-CoT"]
    for value in settings:
        args += ["--set", value]
    result = sct_cli(site, *args)
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in (out / "data" / "train.jsonl").read_text().splitlines()]
    assert len(rows) == 12 and {r["family"] for r in rows} == {"switch"}


# --- the library on an isolated instance -----------------------------------------------------------

@pytest.fixture
def no_default(monkeypatch):
    """The process-wide instance is gone, and making it fails."""
    def refuse():
        raise AssertionError("the process-wide Sct was asked for")

    monkeypatch.setattr(sct_sdk.host, "_default", None)
    monkeypatch.setattr(sct_sdk.host, "default_sct", refuse)
    monkeypatch.setattr(sct_sdk, "default_sct", refuse)


@pytest.mark.parametrize("workers", [1, 2])
def test_an_isolated_instance_builds_suites_and_data_alone(site, tmp_path, no_default, workers):
    from sct_data import BuildConfig, build_dataset, single_domain_mix
    from sct_eval import load_tasks
    from sct_suites.export import SuiteWriter

    sct = Sct(create_plugin_manager(plugins=[lamps_module(site)]))  # the installed plugins and one more
    assert "lamps" in sct.suites and "lamps" in sct.problem_samplers
    report = SuiteWriter(sct, sct.suites.get("lamps"), tmp_path / "suite").build(4)
    assert [r["optimal_length"] for r in report.rows] == [t.length for t in sct.suites.get("lamps").tasks(4)]
    assert [t.id for t in load_tasks(sct, "lamps", n=3)] == ["lamps-0000", "lamps-0001", "lamps-0002"]
    mix = single_domain_mix(sct, domain="lamps", n=8, max_length=12)
    # workers forked from the build share its instance: a fresh one would know no suite "lamps"
    result = build_dataset(sct, tmp_path / "data", BuildConfig(mix=mix, cot="none"), workers=workers)
    assert len(result.rows) == 9 and {r["family"] for r in result.rows} == {"switch"}
    assert sct_sdk.host._default is None


def test_an_instance_without_the_builtin_suites_builds_from_random_walks(tmp_path, no_default):
    from sct_data import BuildConfig, build_dataset, single_domain_mix

    sct = Sct(create_plugin_manager(env={"SCT_DISABLE_PLUGINS": "suites"}))
    assert not len(sct.suites) and "blocksworld" not in sct.domain_sources
    seed = tmp_path / "seed.pddl"
    seed.write_text("(define (problem three) (:domain blocksworld) (:objects b2 b3 b4 r0 t1)"
                    " (:init (obj b2) (obj b3) (obj b4) (robot r0) (table t1) (hand_free r0) (on-table b2 t1)"
                    " (on-table b3 t1) (on-table b4 t1) (top b2) (top b3) (top b4))"
                    " (:goal (and (above b2 b3))))")
    domain = Path(importlib.util.find_spec("sct_suites").origin).parent / "domains" / "blocksworld.pddl"
    mix = single_domain_mix(sct, domain=str(domain), problems=(str(seed),), n=6, max_length=4)
    result = build_dataset(sct, tmp_path / "data", BuildConfig(mix=mix, cot="none"), workers=1)
    assert len(result.rows) == 7 and {r["certified_by"] for r in result.rows} == {"astar-optimal"}
    assert sct_sdk.host._default is None

"""Limits that hold everywhere: ``--timeout`` and ``--memory-limit`` bound parsing, grounding
and search alike, and the message names the phase (``sct_sdk.budget``)."""

from __future__ import annotations

import inspect
import json
import re
import resource
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from sct_sdk import Sct, budget
from sct_sdk.budget import Budget, LimitExceeded, backstops
from sct_sdk.errors import SctError
from sct_sdk.planners import SearchResult, SolveStatus

from .conftest import IPC_CORPUS

BLOCKS_DOMAIN = IPC_CORPUS / "blocks" / "domain.pddl"
BLOCKS_SMALL = IPC_CORPUS / "blocks" / "probBLOCKS-4-1.pddl"

#: one 4-parameter action over n objects whose preconditions are all true in the initial
#: state: relaxed reachability grounds n**4 operators (24 million for 70), minutes and GBs
HEAVY_DOMAIN = """(define (domain heavy) (:requirements :strips :typing) (:types obj)
 (:predicates (p ?x - obj) (q ?a ?b ?c ?d - obj))
 (:action a :parameters (?a ?b ?c ?d - obj)
  :precondition (and (p ?a) (p ?b) (p ?c) (p ?d)) :effect (q ?a ?b ?c ?d)))"""

TIME_LINE = re.compile(r"sct solve: time limit during (\w+) after (\d+\.\d) s")
MEMORY_LINE = re.compile(r"sct solve: memory limit of (\d+) MB during (\w+) \((\d+) MB in use\)")


def heavy_problem(n: int) -> str:
    objects = " ".join(f"o{i}" for i in range(n))
    init = " ".join(f"(p o{i})" for i in range(n))
    return f"(define (problem heavy) (:domain heavy) (:objects {objects} - obj) (:init {init}) (:goal (q o0 o1 o2 o3)))"


@pytest.fixture(scope="module")
def heavy(tmp_path_factory) -> tuple[str, str]:
    folder = tmp_path_factory.mktemp("heavy")
    (folder / "domain.pddl").write_text(HEAVY_DOMAIN)
    (folder / "problem.pddl").write_text(heavy_problem(70))
    return str(folder / "domain.pddl"), str(folder / "problem.pddl")


def _safety_net() -> None:  # a child that runs away from its limits must not take the machine
    resource.setrlimit(resource.RLIMIT_AS, (6 * 1024**3, resource.RLIM_INFINITY))


def sct_process(*args: str, timeout: float = 60) -> tuple[subprocess.CompletedProcess, float]:
    """The real console script, and its wall-clock seconds."""
    exe = Path(sys.executable).with_name("sct")
    started = time.perf_counter()
    done = subprocess.run([str(exe), *args], check=False, capture_output=True, text=True, timeout=timeout,
                          preexec_fn=_safety_net)
    return done, time.perf_counter() - started


def one_line(stderr: str) -> str:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


# --- the CLI: each phase -----------------------------------------------------------------------
def test_grounding_past_the_time_limit_exits_3_naming_grounding(heavy):
    done, wall = sct_process("solve", *heavy, "--timeout", "2")
    assert done.returncode == 3, done.stderr
    match = TIME_LINE.fullmatch(one_line(done.stderr))
    assert match and match[1] == "grounding", done.stderr
    assert 2.0 <= float(match[2]) < 4.0
    assert wall < 15, wall
    assert done.stdout == ""


def test_grounding_timeout_as_json_has_status_and_phase(heavy):
    done, _ = sct_process("solve", *heavy, "--timeout", "2", "--json")
    assert done.returncode == 3, done.stderr
    data = json.loads(done.stdout)
    assert (data["status"], data["phase"], data["plan"]) == ("timeout", "grounding", None)
    assert data["message"].startswith("time limit during grounding after ")


def test_parsing_past_the_time_limit_names_parsing(tmp_path):
    problem = tmp_path / "huge.pddl"  # 20,000 objects and facts: about a second to read here
    problem.write_text(heavy_problem(20_000))
    domain = tmp_path / "domain.pddl"
    domain.write_text(HEAVY_DOMAIN)
    done, wall = sct_process("solve", str(domain), str(problem), "--timeout", "0.05", "--json")
    assert done.returncode == 3, done.stderr
    data = json.loads(done.stdout)
    assert (data["status"], data["phase"]) == ("timeout", "parsing"), data
    assert re.fullmatch(r"time limit during parsing after \d+\.\d s", data["message"])
    assert wall < 10


def tower_problem(n: int) -> str:
    """Reverse a tower of ``n`` blocks: far beyond an optimal search's reach for 40."""
    names = [f"b{i}" for i in range(n)]
    init = " ".join(f"(on b{i} b{i + 1})" for i in range(n - 1)) + f" (ontable b{n - 1}) (clear b0) (handempty)"
    goal = " ".join(f"(on b{i + 1} b{i})" for i in range(n - 1))
    return f"(define (problem tower) (:domain blocks) (:objects {' '.join(names)}) (:init {init}) (:goal (and {goal})))"


def test_search_past_the_time_limit_names_search(tmp_path):
    problem = tmp_path / "tower.pddl"
    problem.write_text(tower_problem(40))
    done, _ = sct_process("solve", str(BLOCKS_DOMAIN), str(problem), "--optimal", "--timeout", "3")
    assert done.returncode == 3, done.stderr
    match = TIME_LINE.fullmatch(one_line(done.stderr))
    assert match and match[1] == "search", done.stderr


def _baseline_rss_mb(domain: str, problem: str) -> float:
    """The resident memory of a fresh process once plugins are loaded and the task parsed."""
    script = ("import sys; from sct_sdk import default_sct; from sct_sdk.budget import rss_mb; "
              "s = default_sct(); s.planners; s.load_task(sys.argv[1], sys.argv[2]); print(rss_mb())")
    done = subprocess.run([sys.executable, "-c", script, domain, problem], capture_output=True, text=True,
                          timeout=60, check=True)
    return float(done.stdout)


def test_grounding_past_the_memory_limit_exits_3_naming_memory_and_grounding(heavy):
    limit = int(_baseline_rss_mb(*heavy)) + 50
    done, wall = sct_process("solve", *heavy, "--timeout", "60", "--memory-limit", str(limit))
    assert done.returncode == 3, done.stderr
    match = MEMORY_LINE.fullmatch(one_line(done.stderr))
    assert match, done.stderr
    assert (int(match[1]), match[2]) == (limit, "grounding")
    assert int(match[3]) >= limit
    assert wall < 20


def test_a_generous_memory_limit_leaves_a_solve_alone():
    done, _ = sct_process("solve", str(BLOCKS_DOMAIN), str(BLOCKS_SMALL), "--memory-limit", "4096", "--json")
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["status"] == "solved" and data["phase"] is None


def test_fast_downward_still_solves_from_the_cli():
    pytest.importorskip("up_fast_downward")
    done, _ = sct_process("solve", str(BLOCKS_DOMAIN), str(BLOCKS_SMALL), "--planner", "fast-downward",
                          "--timeout", "60", "--memory-limit", "2048", "--json", timeout=120)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert (data["status"], data["planner"], data["length"]) == ("solved", "fast-downward", 10)


# --- the library -------------------------------------------------------------------------------
def test_check_is_a_no_op_without_a_budget():
    assert budget.current() is None
    for _ in range(10 * budget.CHECK_EVERY):
        budget.check()


def test_nested_phases_name_the_innermost_and_restore_the_outer():
    run = Budget(timeout_s=0.05)
    with run.phase("parsing"):
        assert budget.current() is run and run.phase_name == "parsing"
        with pytest.raises(LimitExceeded) as stop, run.phase("grounding"):
            assert run.phase_name == "grounding"
            while True:
                budget.check()
        assert run.phase_name == "parsing"
    assert budget.current() is None
    exc = stop.value
    assert (exc.status, exc.phase, exc.exit_code) == ("timeout", "grounding", 3)
    assert isinstance(exc, SctError)
    assert 0.05 <= exc.elapsed_s < 0.5
    assert str(exc) == f"time limit during grounding after {exc.elapsed_s:.1f} s"


def test_messages_read_as_the_cli_prints_them():
    assert str(LimitExceeded("timeout", "grounding", 30.04)) == "time limit during grounding after 30.0 s"
    assert str(LimitExceeded("memory-limit", "grounding", 3.0, limit_mb=4096, used_mb=4113.4)) == (
        "memory limit of 4096 MB during grounding (4113 MB in use)")
    assert str(LimitExceeded("timeout", "", 2.0)) == "time limit after 2.0 s"


def test_a_phase_entered_past_the_deadline_names_the_phase_that_used_the_time():
    run = Budget(timeout_s=0.01)
    with run.phase("parsing"):
        time.sleep(0.03)
    with pytest.raises(LimitExceeded) as stop, run.phase("grounding"):
        raise AssertionError("not entered")
    assert stop.value.phase == "parsing"
    with pytest.raises(LimitExceeded):  # it stays stopped
        run.check()


def test_memory_past_the_limit_and_memory_error_name_the_phase():
    run = Budget(memory_limit_mb=20, memory_baseline_mb=budget.rss_mb())
    hold = []
    with pytest.raises(LimitExceeded) as stop, run.phase("grounding"):
        while True:
            hold.append(bytearray(1024 * 1024))
            budget.check()
    del hold
    assert (stop.value.status, stop.value.phase, stop.value.limit_mb) == ("memory-limit", "grounding", 20)
    assert stop.value.used_mb > 20
    with pytest.raises(LimitExceeded) as stop, Budget().phase("search"):
        raise MemoryError
    assert (stop.value.status, stop.value.phase) == ("memory-limit", "search")
    assert str(stop.value).startswith("out of memory during search (")


def test_the_library_solve_reports_the_search_phase(sct):
    task = sct.load_task(BLOCKS_DOMAIN, BLOCKS_SMALL)
    from sct_sdk.model import Task

    tower = Task(task.domain, sct.parse_problem(tower_problem(40), task.domain))
    result = sct.solve(tower, "astar", timeout_s=2)
    assert (result.status, result.phase) == (SolveStatus.TIMEOUT, "search")
    assert result.message.startswith("time limit during search after ")
    assert sct.solve(task, "gbfs", timeout_s=10).phase is None


def test_a_solve_inside_a_budget_counts_from_the_budget_start(sct, ipc_corpus):
    task = sct.load_task(ipc_corpus / "blocks/domain.pddl", ipc_corpus / "blocks/probBLOCKS-4-1.pddl")
    run = Budget(timeout_s=0.01)
    with run.phase("parsing"):
        time.sleep(0.03)  # the parsing used the whole budget
    with run.activate():
        result = sct.solve(task, "gbfs", timeout_s=60)
    assert (result.status, result.phase) == (SolveStatus.TIMEOUT, "parsing")
    with Budget(timeout_s=60).activate():  # a tighter limit of the call's own still holds
        assert sct.solve(task, "gbfs", timeout_s=0).status is SolveStatus.TIMEOUT


def test_a_planner_that_swallows_the_limit_still_reports_it():
    from sct_sdk import create_plugin_manager, hookimpl

    class Swallowing:
        name, supports_optimal = "swallowing", False

        def solve(self, task, options):
            try:
                with budget.current().phase("grounding"):
                    while True:
                        budget.check()
            except SctError as exc:  # as a planner guarding compile_task would
                return SearchResult(SolveStatus.ERROR, self.name, message=str(exc))

    class Plugin:
        @hookimpl
        def sct_register_planners(self, register):
            register(Swallowing())

    sct = Sct(create_plugin_manager(plugins=[Plugin()]))
    task = sct.load_task(BLOCKS_DOMAIN, BLOCKS_SMALL)
    result = sct.solve(task, "swallowing", timeout_s=0.05)
    assert (result.status, result.phase) == (SolveStatus.TIMEOUT, "grounding")


def _grounding_calls_check() -> bool:
    from sct_sdk.grounding import compile as compile_module
    from sct_sdk.grounding import reachability

    return all("check()" in inspect.getsource(m) for m in (compile_module, reachability))


@pytest.mark.skipif(not _grounding_calls_check(), reason="the grounder calls no sct_sdk.budget.check() yet")
def test_the_library_solve_stops_grounding_at_the_time_limit(sct, heavy):
    task = sct.load_task(*heavy)
    started = time.perf_counter()
    result = sct.solve(task, "gbfs", timeout_s=1)
    assert (result.status, result.phase) == (SolveStatus.TIMEOUT, "grounding")
    assert time.perf_counter() - started < 3


# --- the backstops -----------------------------------------------------------------------------
main_thread_only = pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                                      reason="SIGALRM needs the main thread")


@main_thread_only
def test_the_backstop_stops_a_loop_that_never_checks_and_restores_the_handler():
    before, limits = signal.getsignal(signal.SIGALRM), resource.getrlimit(resource.RLIMIT_AS)
    run = Budget(timeout_s=0.2, memory_limit_mb=100_000)
    started = time.perf_counter()
    with pytest.raises(LimitExceeded) as stop, backstops(run), run.phase("grounding"):
        assert signal.getsignal(signal.SIGALRM) is not before
        assert resource.getrlimit(resource.RLIMIT_AS) != limits
        while True:
            pass
    assert (stop.value.status, stop.value.phase) == ("timeout", "grounding")
    assert time.perf_counter() - started < 2
    assert signal.getsignal(signal.SIGALRM) is before
    assert resource.getrlimit(resource.RLIMIT_AS) == limits
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


@main_thread_only
def test_the_backstop_waits_out_the_grace_of_a_planner_that_stops_itself():
    run = Budget(timeout_s=0.1)
    with backstops(run), run.phase("planning", grace_s=1.0):
        time.sleep(0.5)  # past the deadline, within the grace: no interruption
    assert run.stopped is None


def test_the_search_node_bound_still_holds():
    from sct_search.limits import Limits

    limits = Limits(None, 1, 64, budget=Budget())
    assert limits.exceeded(10) is None
    stop = limits.exceeded(10**6)
    assert stop.status is SolveStatus.MEMORY and stop.phase == "search"
    assert re.fullmatch(r"memory limit of 1 MB during search \(about \d+ MB in 1000000 stored search nodes\)",
                        stop.message)

"""The paper's robot experiment (.tex 659-661, its table): perceive the scene's initial state,
plan from what was perceived, execute the plan, and count a trial a success when the true goal
holds in the executor's true final state.

Cells: scene (``room``: the tabletop Room task, 13 steps; ``lab``: prepare-experiment with a
water bath, 8 steps) x planner (``gbfs``, or a model spec planning from the paper's evaluation
prompt) x perception (``rule``: the rule classifier on the true poses; ``noise:P``: that with
atoms dropped, added and swapped at rate ``P`` each; ``vlm:MODEL``: a vision model on the
executor's camera image).  Execution is open loop: a mismatch between what the executor
perceives after a step and what the plan predicted ends the trial, unless ``replan`` > 0, when
the scene is perceived again (with the same noise) and planned from anew, up to ``replan``
times.  Each trial is one record of ``results.jsonl`` (resumable: records already there are
kept, nothing is run twice).

What the executor (a robot backend) is asked: ``execute(task, plan, scene=Scene, world=World)``
runs ``plan`` (made for ``task``, the perceived one) with the bodies starting at ``world`` (the
true one) and returns an ``ExecutionReport`` whose ``data["world"]`` is the true ``World`` at the
end; for ``vlm:`` perception, ``render(task, scene=Scene, world=World)`` is its camera image.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterable

from sct_sdk.errors import SctError
from sct_sdk.model import Plan, State, Task
from sct_sdk.listformat import extract_final
from sct_sdk.planners import SolveStatus
from sct_sdk.prompts import evaluation_messages
from sct_sdk.replies import reply_texts
from sct_sdk.resultlog import ResultLog

from .noise import PerceptionNoise
from .rule import rule_state
from .scene import Scene
from .skills import SkillError
from .world import World, initial_world

if TYPE_CHECKING:
    from sct_sdk import Sct

#: scene name -> (domain source, problem file in scenes/)
SCENES = {"room": ("tabletop", "room.pddl"), "lab": ("prepare-experiment", "lab.pddl")}
PERCEPTIONS = ("rule", "noise:0.05", "noise:0.1", "noise:0.2")
#: the planner's search limit per trial (seconds)
PLAN_TIMEOUT = 30.0


@dataclass(frozen=True)
class Cell:
    scene: str
    planner: str
    perception: str

    def record_id(self, trial: int) -> str:
        return f"{self.scene}/{self.planner}/{self.perception}/{trial}"


def scene_task(sct: "Sct", name: str) -> Task:
    """The true task of the experiment scene ``name`` (room, lab)."""
    if name not in SCENES:
        raise SctError(f"unknown experiment scene '{name}' (scenes: {', '.join(SCENES)})")
    source, problem = SCENES[name]
    domain = sct.domain_sources.get(source).load_domain()
    text = resources.files("sct_robot").joinpath("scenes", problem).read_text(encoding="utf-8")
    from sct_pddl import parse_problem

    return Task(domain, parse_problem(text, domain, f"sct_robot/scenes/{problem}"))


def check_perception(spec: str) -> str:
    """``spec`` if it names a perception of the experiment, else an ``SctError`` saying which do."""
    if spec == "rule" or spec.startswith("vlm:") and len(spec) > 4:
        return spec
    if spec.startswith("noise:"):
        try:
            rate = float(spec[6:])
        except ValueError:
            rate = -1.0
        if 0.0 <= rate <= 1.0:
            return spec
    raise SctError(f"perception '{spec}': write rule, noise:P (P a rate in [0, 1]) or vlm:MODEL")


class Trial:
    """One trial of one cell: perceive, plan, execute (and replan), judged on the true state."""

    def __init__(self, sct: "Sct", cell: Cell, trial: int, executor: str, replan: int, options: dict[str, Any]):
        self.sct, self.cell, self.trial, self.replan, self.options = sct, cell, trial, replan, options
        self.backend = sct.robot_backends.get(executor)
        self.truth = scene_task(sct, cell.scene)
        self.scene = Scene.for_task(self.truth)
        self.perceived = 0  # perceptions so far (each draws its own noise)

    def perceive(self, world: World) -> State:
        perception = self.cell.perception
        true_state = rule_state(self.truth, self.scene, world)
        if perception == "rule":
            return true_state
        if perception.startswith("noise:"):
            rate = float(perception[6:])
            noise = PerceptionNoise(drop=rate, add=rate, swap=rate, seed=self.trial)
            return noise.apply(true_state, self.truth, trial=self.perceived)
        image = self.backend.render(self.truth, scene=self.scene, world=world)
        return self.sct.perception_backends.get("vlm").perceive(self.truth, model=perception[4:], image=image,
                                                                  trial=self.trial)

    def plan(self, task: Task) -> Plan | None:
        planner = self.cell.planner
        if planner in self.sct.planners:
            result = self.sct.solve(task, planner, timeout_s=PLAN_TIMEOUT)
            return result.plan if result.status is SolveStatus.SOLVED else None
        reply = self.sct.model(planner).chat(evaluation_messages(task), **self.options.get("model_options", {}))
        final = extract_final(reply_texts(reply)[0])
        if final is None:
            return None
        try:
            return self.sct.parse_plan(final, task)
        except SctError:
            return None

    def run(self) -> dict[str, Any]:
        started = time.monotonic()
        world = initial_world(self.truth, self.scene)
        record: dict[str, Any] = {"id": self.cell.record_id(self.trial), "scene": self.cell.scene,
                                  "planner": self.cell.planner, "perception": self.cell.perception,
                                  "trial": self.trial, "replans": 0, "steps": 0}
        outcome = "not run"
        for attempt in range(self.replan + 1):
            state = self.perceive(world)
            self.perceived += 1
            if attempt == 0:
                record["perception_errors"] = len(state ^ rule_state(self.truth, self.scene, world))
            task = Task(self.truth.domain, replace(self.truth.problem, init=state))
            plan = self.plan(task)
            if plan is None:
                outcome = "no plan"
                break
            try:
                report = self.backend.execute(task, plan, scene=self.scene, world=world, **self.options.get("execute", {}))
            except SkillError as exc:
                outcome = f"refused: {exc}"
                break
            record["steps"] += report.completed
            world = report.data["world"]
            if report.ok:
                outcome = "executed"
                break
            outcome = f"stopped: {report.message}"
            record["replans"] = attempt + 1 if attempt < self.replan else attempt
        final = rule_state(self.truth, self.scene, world)
        record["success"] = _goal_holds(self.truth, final)
        record["outcome"] = outcome
        record["seconds"] = round(time.monotonic() - started, 3)
        return record


def _goal_holds(task: Task, state) -> bool:
    """True when ``task``'s goal holds in ``state``: its literals, and (ADL) its formulas on the
    state with its derived atoms."""
    goal = task.problem.goal
    if not (goal.formulas or task.domain.axioms):
        return set(goal.positive) <= state and state.isdisjoint(goal.negative)
    from sct_sdk.formulas import ObjectIndex, condition_holds, derive

    objects_of = ObjectIndex.of(task)
    return condition_holds(goal, derive(state, task.domain, objects_of), objects_of=objects_of)


def run_experiment(sct: "Sct", out: str | Path, *, trials: int = 20, scenes: Iterable[str] = ("room", "lab"),
                   planners: Iterable[str] = ("gbfs",), perceptions: Iterable[str] = PERCEPTIONS,
                   executor: str = "pybullet", replan: int = 0, options: dict[str, Any] | None = None) -> list[dict]:
    """Every cell's trials into ``out/results.jsonl`` (those already there are kept); the records."""
    if trials < 1:
        raise SctError(f"trials: {trials} (at least 1)")
    if replan < 0:
        raise SctError(f"replan: {replan} (0 or more)")
    cells = [Cell(s, p, check_perception(q)) for s in scenes for p in planners for q in perceptions]
    for cell in cells:
        scene_task(sct, cell.scene)
    sct.robot_backends.get(executor)
    Path(out).mkdir(parents=True, exist_ok=True)
    log = ResultLog(Path(out) / "results.jsonl")
    todo = [(cell, k) for cell in cells for k in range(trials) if cell.record_id(k) not in log]
    total = len(cells) * trials
    progress = sct.progress("robot experiment", total, unit="trials")
    for done, (cell, k) in enumerate(todo, start=total - len(todo) + 1):
        log.append(Trial(sct, cell, k, executor, replan, options or {}).run())
        progress.update(done, info=cell.record_id(k))
    progress.finish()
    return [log.records[cell.record_id(k)] for cell in cells for k in range(trials)]


def success_table(records: Iterable[dict]) -> dict[str, dict[tuple[str, str], tuple[int, int]]]:
    """perception -> (planner, scene) -> (successes, trials): the paper's table."""
    table: dict[str, dict[tuple[str, str], tuple[int, int]]] = {}
    for r in records:
        cell = table.setdefault(r["perception"], {})
        won, total = cell.get((r["planner"], r["scene"]), (0, 0))
        cell[(r["planner"], r["scene"])] = (won + bool(r["success"]), total + 1)
    return table

"""The work units of a build and the worker-side code that runs them.

Three kinds, each a pure function of the build config and the unit (so a unit that ran twice,
e.g. before and after a crash, gives the same records):

- ``keys``: the canonical keys of tasks of an evaluation suite (no problem may repeat one);
- ``sample``: draw task ``index`` of a mix entry, draw number ``attempt`` (a new attempt is
  asked for when a draw duplicates another problem or an evaluation task);
- ``example``: turn an accepted draw into a dataset row (plan choice, CoT, chat messages).

``run_unit(config, unit)`` is what a worker process (or a Ray task) calls; it keeps one
context per config in the process, so domains are parsed and plugins loaded once.  The
builder makes that context on its own ``Sct`` (:func:`context_for`): units run in its process
and in worker processes forked from it use that instance; a worker that starts afresh (a Ray
task, a spawned process) loads the installed plugins and ``BuildConfig.plugins``.
"""

from __future__ import annotations

import importlib
import json
import random
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.model import Domain, Plan, Task
from sct_sdk.suites import Suite, domain_text

from .config import BuildConfig
from .critique import CRITIQUE_COT, critique_messages
from .mix import MixEntry, task_id
from .problems import (
    plan_from_json,
    plan_to_json,
    problem_from_json,
    problem_key,
    problem_to_json,
)
from .traces import PlanTracer

if TYPE_CHECKING:
    from sct_sdk import Sct

#: the CoT writers that read a search trace (the others get none).
TRACED_WRITERS = ("symbolic", "symbol-only")

#: the ``cot`` values that are no CoT writer: plan-only targets and tool-critique conversations
DATA_MODES = ("none", CRITIQUE_COT)

#: draws of a task from one family before a repeating family yields to the next
FAMILY_ATTEMPTS = 4

Unit = tuple  # ("keys", suite, seed, indices) | ("sample", entry, [(index, attempt)]) | ("example", records)


def sample_id(entry: str, index: int, attempt: int) -> str:
    return f"sample/{entry}/{index}/{attempt}"


def example_id(entry: str, index: int) -> str:
    return f"example/{entry}/{index}"


def keys_id(suite: str, seed: int, index: int) -> str:
    return f"keys/{suite}/{seed}/{index}"


@dataclass
class WorkerContext:
    """Everything a worker builds once per config: plugins, domains, families, the CoT writer."""

    config: BuildConfig
    sct: "Sct"
    domains: dict[str, Domain] = field(default_factory=dict)
    families: dict[str, tuple] = field(default_factory=dict)
    writer: Any = None
    untraced: set = field(default_factory=set)
    tracer: PlanTracer = field(default_factory=PlanTracer)

    @classmethod
    def create(cls, config: BuildConfig, sct: "Sct | None" = None) -> WorkerContext:
        """The context of ``config`` on ``sct`` (default: a new instance of the installed
        plugins and ``config.plugins``)."""
        if sct is None:
            from sct_sdk import Sct, create_plugin_manager

            sct = Sct(create_plugin_manager(plugins=[importlib.import_module(name) for name in config.plugins]))
        ctx = cls(config, sct)
        ctx.writer = ctx._writer()  # first: an unknown CoT writer is refused before any parsing
        for entry in config.mix.entries:
            ctx.families[entry.name] = ctx._families(entry)
        return ctx

    def _families(self, entry: MixEntry) -> tuple:
        if entry.walk is not None:
            from .walk import RandomWalkFamily

            walk = entry.walk
            domain = self.sct.parse_domain(walk.domain_pddl, f"{entry.name}.pddl")
            seeds = tuple(self.sct.parse_problem(text, domain, f"{entry.name}-seed{i}.pddl")
                          for i, text in enumerate(walk.problems_pddl))
            self.domains[domain.name] = domain
            family = RandomWalkFamily(domain, seeds, min_length=entry.min_length, max_length=entry.max_length,
                                      scramble=walk.scramble, goal=walk.goal, sct=self.sct)
            family.check()
            return (family,)
        suite = registered_suite(self.sct, entry.suite)
        for family in suite.families:
            self.domain_of_file(family.domain_file)
        return suite.families

    def domain_of_file(self, filename: str) -> Domain:
        """The parsed domain of a family's ``domain_file`` (its domain source's text)."""
        name = filename.removesuffix(".pddl")
        if name not in self.domains:
            self.domains[name] = self.sct.parse_domain(domain_text(self.sct, filename), filename)
        return self.domains[name]

    def _writer(self):
        cot = self.config.cot
        if cot in DATA_MODES:
            return None
        if cot not in self.sct.cot_writers:
            raise SctError(f"unknown CoT writer '{cot}' (available: {', '.join(cot_names(self.sct))})")
        if cot == "llm":
            from sct_cot import LlmCotWriter

            return LlmCotWriter(model=self.config.model, sct=self.sct, seed=self.config.mix.seed)
        return self.sct.cot_writers.get(cot)


def cot_names(sct: "Sct") -> tuple[str, ...]:
    """The ``BuildConfig.cot`` values a build on ``sct`` takes: the names of its registered CoT
    writers (sorted), then ``DATA_MODES``."""
    return (*sct.cot_writers.names(), *DATA_MODES)


def registered_suite(sct: "Sct", name: str | None) -> Suite:
    """The registered ``Suite`` called ``name`` (``SctError`` naming the installed ones)."""
    if name not in sct.suites:
        raise SctError(f"unknown suite '{name}' (available: {', '.join(sct.suites.names()) or 'none installed'})")
    return sct.suites.get(name)


_CONTEXTS: dict[str, WorkerContext] = {}


def context_for(config: BuildConfig, sct: "Sct | None" = None) -> WorkerContext:
    """This process's context of ``config``: made on ``sct`` when given (the builder's; its
    forked workers inherit it), else the one made before, else one of the installed plugins."""
    key = config.fingerprint()
    ctx = _CONTEXTS.get(key)
    if ctx is None or (sct is not None and ctx.sct is not sct):
        ctx = _CONTEXTS[key] = WorkerContext.create(config, sct)
    return ctx


def run_unit(config_json: dict, unit: Unit) -> list[dict]:
    """Run one work unit; returns its records (each with a unique ``id``)."""
    ctx = context_for(BuildConfig.from_json(config_json))
    kind = unit[0]
    if kind == "keys":
        return _keys(ctx, *unit[1:])
    if kind == "sample":
        return _samples(ctx, *unit[1:])
    if kind == "example":
        return [_example(ctx, record) for record in unit[1]]
    raise ValueError(f"unknown work unit {kind!r}")


# --- keys of evaluation suites ------------------------------------------------------------------
def _keys(ctx: WorkerContext, suite_name: str, seed: int, indices: list[int]) -> list[dict]:
    suite = registered_suite(ctx.sct, suite_name)
    return [{"id": keys_id(suite_name, seed, i), "key": problem_key(suite.task(i, seed).task.problem)}
            for i in indices]


# --- drawing problems -----------------------------------------------------------------------------
def entry_suite(ctx: WorkerContext, entry: MixEntry, index: int, attempt: int):
    """The ``Suite`` that draws task ``index`` of ``entry`` at ``attempt``: the entry's families
    (rotated every ``FAMILY_ATTEMPTS`` attempts, so a family that keeps repeating itself yields
    to the next while one repeat does not change the task's family), its length distribution,
    and a random stream of its own (named after mix, entry and attempt)."""
    families = ctx.families[entry.name]
    k = attempt // FAMILY_ATTEMPTS % len(families)
    families = families[k:] + families[:k]
    name = f"train/{ctx.config.mix.name}/{entry.name}/{attempt}"
    if entry.distribution in ("normal", "natural"):
        suite = Suite(name, entry.name, families, distribution=entry.distribution, mean=entry.mean, sd=entry.sd)
        return suite.with_options(min_length=entry.min_length, max_length=entry.max_length)
    suite = Suite(name, entry.name, families)
    return suite.with_options(entry.min_length, entry.max_length, bucket=entry.bucket_label(index))


def _samples(ctx: WorkerContext, entry_name: str, draws: list[tuple[int, int]]) -> list[dict]:
    entry = ctx.config.mix.entry(entry_name)
    out = []
    for index, attempt in draws:
        st = entry_suite(ctx, entry, index, attempt).task(index, ctx.config.mix.seed)
        problem = st.task.problem
        out.append({
            "id": sample_id(entry_name, index, attempt), "entry": entry_name, "index": index, "attempt": attempt,
            "family": st.task.family, "bucket": st.bucket, "optimal_length": st.length,
            "certified_by": st.task.method, "key": problem_key(problem),
            "problem": problem_to_json(problem), "plan": plan_to_json(st.task.plan),
        })
    return out


# --- dataset rows -----------------------------------------------------------------------------------
def _choose_plan(ctx: WorkerContext, task: Task, optimal: Plan, row_id: str):
    """The target plan: the planner's (with its trace) for a ``suboptimal`` share of the problems
    short enough for it, else the certified optimal plan."""
    cfg = ctx.config
    pick = random.Random(f"{cfg.mix.seed}/plan/{row_id}").random()
    if pick >= cfg.suboptimal or len(optimal) >= cfg.planner_max_length:
        return optimal, None, "optimal"
    want_trace = cfg.cot in TRACED_WRITERS and cfg.planner not in ctx.untraced
    try:
        result = ctx.sct.solve(task, planner=cfg.planner, trace=want_trace, timeout_s=cfg.planner_timeout_s)
    except SctError:
        if not want_trace:
            raise
        ctx.untraced.add(cfg.planner)  # a planner that records no traces (e.g. Fast Downward)
        result = ctx.sct.solve(task, planner=cfg.planner, timeout_s=cfg.planner_timeout_s)
    if not result.solved:
        return optimal, None, "optimal"
    return result.plan, result.trace, "planner"


def _assistant(ctx: WorkerContext, task: Task, plan: Plan, trace) -> str:
    from sct_sdk.listformat import format_plan
    from sct_sdk.prompts import task_names

    if ctx.writer is None:
        return f"<FINAL>{format_plan(plan, task_names(task))}</FINAL>"
    if trace is None and ctx.config.cot in TRACED_WRITERS:
        trace = ctx.tracer.trace(task, plan)
    return ctx.writer.write(task, plan, trace)


def _user_prompt(ctx: WorkerContext, task: Task) -> list[dict]:
    from sct_sdk.prompts import GENERAL_REQUEST, task_messages

    style = ctx.config.prompt_style
    if not ctx.config.rephrase:
        return task_messages(task, style)
    from sct_cot import paraphrase_problem

    setting = paraphrase_problem(task, seed=ctx.config.mix.seed)
    return task_messages(task, style, general_request=f"{setting} {GENERAL_REQUEST}")


def _example(ctx: WorkerContext, record: dict) -> dict:
    from sct_sdk.listformat import format_condition, format_plan, format_state

    entry, index = record["entry"], record["index"]
    row_id = task_id(entry, index)
    problem = problem_from_json(record["problem"])
    domain = ctx.domains[problem.domain_name]
    problem = replace(problem, name=row_id)
    task = Task(domain, problem)
    optimal = plan_from_json(record["plan"])
    plan, trace, source = _choose_plan(ctx, task, optimal, row_id)
    verdict = ctx.sct.validate(task, plan)
    if not verdict.success:
        failure = verdict.first_failure.reason if verdict.first_failure else "the goal is not reached"
        raise SctError(f"{row_id}: the {source} plan does not validate: {failure}")
    base = {"id": example_id(entry, index), "attempt": record["attempt"]}
    extra: dict[str, Any] = {}
    if ctx.config.cot == CRITIQUE_COT:
        messages, tools = critique_messages(ctx.sct, task, plan, _user_prompt(ctx, task), row_id)
        extra["tools"] = json.dumps(tools)
    else:
        try:
            assistant = _assistant(ctx, task, plan, trace)
        except SctError as exc:
            if ctx.config.cot != "llm":
                raise
            # every reply of the language model was rejected: the problem is left out, with the reason
            return {**base, "status": "rejected", "reason": str(exc)}
        messages = [*_user_prompt(ctx, task), {"role": "assistant", "content": assistant}]
    row = {
        "id": row_id, "suite": entry, "family": record["family"], "domain": problem.domain_name,
        "bucket": record["bucket"], "optimal_length": record["optimal_length"],
        "certified_by": record["certified_by"], "plan_length": len(plan), "plan_source": source,
        "plan_optimal": len(plan) == record["optimal_length"], "init": format_state(problem.init),
        "goal": format_condition(problem.goal), "plan": format_plan(plan),
        "problem_pddl": ctx.sct.write_problem(problem, domain), "cot": ctx.config.cot,
        "prompt_style": ctx.config.prompt_style, "messages": messages, **extra,
    }
    if any(e.walk is not None for e in ctx.config.mix.entries):  # a user's domain: rows carry it
        walk = ctx.config.mix.entry(entry).walk
        row["domain_pddl"] = walk.domain_pddl if walk is not None else ctx.sct.write_domain(domain)
    return {**base, "status": "ok", "row": row}

"""Write a built suite: PDDL files, IPC plans, the list-format JSONL, and a length histogram.

Layout of the output folder::

    suite.json                 what was built (suite, seed, length options): a resume must match
    suite.jsonl                one row per task (ResultLog: append-only, survives a crash)
    domains/<domain>.pddl      the domain(s) the problems are written for
    problems/<task id>.pddl    each problem
    plans/<task id>.plan       each optimal plan, IPC format
    distribution.png           histogram of optimal lengths with the bucket boundaries

A row holds the task's ``id``, ``index``, ``suite``, ``family``, ``seed``, ``bucket``,
``optimal_length``, ``certified_by``, ``domain``, the three file paths, and ``init``, ``goal``
and ``plan`` in the paper's list format (``[[on-table, 5, 1], [top, 4], ...]``).  Blocksworld
rows write objects as integers (``r0`` -> 0, ``t1`` -> 1, ``b7`` -> 7); the unseen suites write
the vocabulary names.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from sct_sdk.errors import SctError
from sct_sdk.files import claim_folder
from sct_sdk.listformat import format_plan, format_state
from sct_sdk.model import Atom, Plan, Step, Task
from sct_sdk.resultlog import ResultLog
from sct_sdk.suites import Suite, SuiteTask, domain_text

if TYPE_CHECKING:
    from sct_sdk import Sct

_NUMBERED = re.compile(r"^[a-z]+(\d+)$")


def list_term(name: str, style: str) -> str:
    """An object as the list format writes it: its integer (``style == "int"``) or its name."""
    if style == "int":
        m = _NUMBERED.match(name)
        if m is None:
            raise ValueError(f"object '{name}' has no integer form")
        return m.group(1)
    return name


def state_list(atoms: frozenset[Atom] | tuple[Atom, ...], style: str) -> str:
    """Atoms in the list format, sorted, objects as ``list_term`` writes them."""
    return format_state(frozenset(Atom(a.predicate, tuple(list_term(x, style) for x in a.args)) for a in atoms))


def plan_list(plan: Plan, style: str) -> str:
    """A plan in the list format, ``[[unstack, 3, 7, 0], [stack, 3, 4, 0]]``."""
    return format_plan(Plan(tuple(Step(s.name, tuple(list_term(x, style) for x in s.args)) for s in plan)))


@dataclass
class BuildReport:
    """What a build wrote."""

    out: Path
    rows: list[dict]
    reused: int = 0

    def counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for row in self.rows:
            out[row["bucket"]] = out.get(row["bucket"], 0) + 1
        return out


class SuiteWriter:
    """Builds ``suite`` into ``out`` with the plugins of ``sct`` (PDDL, domain sources, progress
    events); resumes a build that stopped part-way."""

    def __init__(self, sct: "Sct", suite: Suite, out: str | Path, seed: int = 0):
        self.sct = sct
        self.suite = suite
        self.out = Path(out)
        self.seed = seed
        self.styles = {f.name: f.list_objects for f in suite.families}
        self.domain_of = {f.name: f.domain_file for f in suite.families}

    def manifest(self) -> dict:
        return {"suite": self.suite.name, "seed": self.seed, "options": self.suite.options}

    def _claim(self) -> None:
        """Make ``out`` this build's folder (``suite.json``), or refuse one holding another build."""
        path = self.out / "suite.json"
        try:
            old = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
        except ValueError:
            old = {}  # claim_folder names the unreadable manifest
        claim_folder(self.out, "suite.json", self.manifest(),
                     f"holds another build ({old.get('suite')}, seed {old.get('seed')}, options {old.get('options')}); "
                     "choose another --out or the same options")

    def row(self, st: SuiteTask) -> dict:
        family = st.task.family
        style = self.styles[family]
        problem = st.task.problem
        goal = problem.goal
        if goal.negative or goal.equal or goal.not_equal or goal.formulas:
            raise SctError(f"task {st.id}: the list format holds a goal of positive atoms only; this goal is "
                           f"{' '.join(goal.literals())}")
        return {
            "id": st.id,
            "index": st.index,
            "suite": st.suite,
            "family": family,
            "seed": self.seed,
            "bucket": st.bucket,
            "optimal_length": st.length,
            "certified_by": st.task.method,
            "domain": problem.domain_name,
            "domain_file": f"domains/{self.domain_of[family]}",
            "problem_file": f"problems/{st.id}.pddl",
            "plan_file": f"plans/{st.id}.plan",
            "init": state_list(problem.init, style),
            "goal": state_list(goal.positive, style),
            "plan": plan_list(st.task.plan, style),
        }

    def build(self, n: int, validate: Callable[[Task, Plan], str | None] | None = None) -> BuildReport:
        """Write tasks ``0..n-1`` (those already logged are kept), reporting progress as
        ``building <suite>``; ``validate`` returns an error message for a plan that fails,
        which stops the build."""
        self._claim()
        domains = {}
        for filename in self.suite.domain_files:
            text = domain_text(self.sct, filename)
            (self.out / "domains").mkdir(exist_ok=True)
            (self.out / "domains" / filename).write_text(text, encoding="utf-8")
            domains[filename.removesuffix(".pddl")] = self.sct.parse_domain(text, filename)
        (self.out / "problems").mkdir(exist_ok=True)
        (self.out / "plans").mkdir(exist_ok=True)
        log = ResultLog(self.out / "suite.jsonl")
        if len(log) > n:
            raise SctError(f"{self.out} already holds {len(log)} tasks of this build; ask for --n {len(log)} or more, "
                           "or choose another --out")
        report = BuildReport(self.out, [], reused=len(log))
        progress = None  # starts with the first task, so that a task out of reach is all a build reports
        for index in range(n):
            task_id = f"{self.suite.name}-{index:04d}"
            if task_id not in log:
                st = self.suite.task(index, self.seed)
                domain = domains[st.task.problem.domain_name]
                if validate is not None:
                    error = validate(Task(domain, st.task.problem), st.task.plan)
                    if error:
                        raise SctError(f"{task_id}: the certified plan does not validate: {error}")
                (self.out / "problems" / f"{task_id}.pddl").write_text(self.sct.write_problem(st.task.problem, domain),
                                                                       encoding="utf-8")
                (self.out / "plans" / f"{task_id}.plan").write_text(
                    "".join(f"{step}\n" for step in st.task.plan) + f"; optimal length = {st.length}\n", encoding="utf-8")
                log.append(self.row(st))
            progress = progress or self.sct.progress(f"building {self.suite.name}", n)
            progress.update(index + 1)
        if progress is not None:
            progress.finish()
        report.rows = sorted(log, key=lambda r: r["index"])
        return report


def plot_distribution(rows: list[dict], suite: Suite, path: str | Path) -> Path:
    """Histogram of optimal plan lengths, one bar per length, dashed bucket boundaries."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    lengths = [r["optimal_length"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 3.6), dpi=120)
    top = max(lengths, default=1)
    ax.hist(lengths, bins=range(0, top + 2), color="#4C72B0", edgecolor="white", align="left")
    for b in suite.buckets[1:]:
        if b.lo <= top + 1:
            ax.axvline(b.lo - 0.5, color="#C44E52", linestyle="--", linewidth=1)
    counts = {}
    for r in rows:
        counts[r["bucket"]] = counts.get(r["bucket"], 0) + 1
    summary = ", ".join(f"{b.label}: {counts.get(b.label, 0)}" for b in suite.buckets)
    ax.set_title(f"{suite.name}: optimal plan lengths (n={len(rows)})\n{summary}", fontsize=9)
    ax.set_xlabel("optimal plan length (actions)")
    ax.set_ylabel("tasks")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path

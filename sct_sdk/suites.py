"""Evaluation suites, a component kind of the core: task families, a plan-length distribution,
and reproducible building.

A plugin registers a ``Suite`` through ``sct_register_suites``; as it is also a
``ProblemSampler`` (``name`` and ``sample``), ``Sct.problem_samplers`` holds it too.  A suite is
made of ``TaskFamily`` objects, each drawing tasks of one PDDL domain with certified optimal
plans; a family's ``domain_file`` (``<name>.pddl``) names the registered domain source
``<name>``, whose ``text()`` is the domain's PDDL (:func:`domain_text`).
Task ``i`` of a suite built with seed ``s`` depends only on ``(suite, s, i)`` (its own
``random.Random``), so a build is reproducible, resumable and extendable to a larger ``n``.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Iterable, Iterator, Protocol

from .components import domain_source_text
from .errors import SctError
from .model import Domain, Plan, Problem

if TYPE_CHECKING:
    from .host import Sct

#: attempts per task before a length target is declared out of reach.
MAX_ATTEMPTS = 400


@dataclass(frozen=True)
class Bucket:
    """Optimal lengths ``lo <= L < hi`` (``hi`` ``None``: no upper end)."""

    label: str
    lo: int
    hi: int | None = None

    def contains(self, length: int) -> bool:
        return length >= self.lo and (self.hi is None or length < self.hi)


#: The paper's difficulty intervals 0-10, 10-20, 20-30 and 30+.
PAPER_BUCKETS = (Bucket("0-10", 0, 10), Bucket("10-20", 10, 20), Bucket("20-30", 20, 30), Bucket("30+", 30))


def bucket_of(length: int, buckets: Iterable[Bucket] = PAPER_BUCKETS) -> str:
    """The label of the bucket holding ``length``."""
    for b in buckets:
        if b.contains(length):
            return b.label
    raise ValueError(f"length {length} is in no bucket")


@dataclass(frozen=True)
class CertifiedTask:
    """A problem, one optimal plan, and how optimality was established."""

    family: str
    problem: Problem
    plan: Plan
    #: the optimality certificate, e.g. ``"gupta-nau"`` or ``"astar-optimal"`` (see docs/suites.md).
    method: str

    @property
    def length(self) -> int:
        return len(self.plan)


class TaskFamily(Protocol):
    """Random tasks of one kind, each certified optimal, aimed at a plan length."""

    name: str
    #: the domain's file name, ``<source>.pddl``: the registered domain source ``<source>``
    #: gives its text (``DomainSource.text``); the problems' domain is named ``<source>`` too.
    domain_file: str
    #: the optimal lengths this family can produce.
    min_length: int
    max_length: int
    #: ``"int"`` when the list format writes objects as integers (Blocksworld), else ``"name"``.
    list_objects: str

    def draw(self, rng: random.Random, target: int) -> CertifiedTask:
        """A random task whose optimal length is near ``target`` (not necessarily equal)."""
        ...


def domain_text(sct: "Sct", domain_file: str) -> str:
    """The PDDL text of a family's ``domain_file``: the ``text()`` of the domain source of
    ``sct`` named after it (``blocksworld.pddl``: ``blocksworld``)."""
    return domain_source_text(sct.domain_sources.get(domain_file.removesuffix(".pddl")))


@dataclass(frozen=True)
class SuiteTask:
    """One task of a built suite."""

    id: str
    index: int
    suite: str
    bucket: str
    task: CertifiedTask

    @property
    def length(self) -> int:
        return self.task.length


@dataclass(frozen=True)
class Suite:
    """A named benchmark: families cycled over task indices, lengths drawn to a distribution.

    ``distribution`` is ``"balanced"`` (task ``i`` falls in bucket ``i mod 4``; a length drawn
    uniformly there is the target, met within one action when possible), ``"normal"``
    (targets ``round(N(mean, sd))`` clipped to ``[min_length, max_length]``, each task within
    one action of its target) or ``"natural"`` (no target: lengths as the families draw them,
    within ``[min_length, max_length]``; for families that fix their own size, ``blocks=``).
    """

    name: str
    description: str
    families: tuple[TaskFamily, ...]
    distribution: str = "balanced"
    min_length: int = 1
    max_length: int = 60
    mean: float = 10.0
    sd: float = 4.0
    buckets: tuple[Bucket, ...] = PAPER_BUCKETS
    default_n: int = 200
    options: dict = field(default_factory=dict, compare=False)

    @property
    def domain_files(self) -> list[str]:
        return sorted({f.domain_file for f in self.families})

    def with_options(self, min_length: int | None = None, max_length: int | None = None,
                     bucket: str | None = None) -> "Suite":
        """This suite restricted to a length range or to one bucket; impossible ranges raise."""
        lo = self.min_length if min_length is None else min_length
        hi = self.max_length if max_length is None else max_length
        if bucket is not None:
            chosen = [b for b in self.buckets if b.label == bucket]
            if not chosen:
                raise SctError(f"suite '{self.name}' has no bucket '{bucket}' (buckets: {', '.join(b.label for b in self.buckets)})")
            b = chosen[0]
            lo, hi = max(lo, b.lo), min(hi, b.hi - 1 if b.hi is not None else hi)
        reach_lo = min(f.min_length for f in self.families)
        reach_hi = max(f.max_length for f in self.families)
        if lo > hi:
            raise SctError(f"suite '{self.name}': minimum length {lo} is above maximum length {hi}")
        if hi < reach_lo or lo > reach_hi:
            raise SctError(f"suite '{self.name}' cannot make tasks with optimal length in [{lo}, {hi}]: "
                           f"its tasks have optimal lengths from {reach_lo} to {reach_hi}")
        restricted = replace(self, min_length=lo, max_length=hi,
                             options={"min_length": lo, "max_length": hi, "bucket": bucket})
        if not restricted._windows():
            raise SctError(f"suite '{self.name}': no bucket overlaps the optimal lengths [{lo}, {hi}]")
        return restricted

    # --- building --------------------------------------------------------------------------
    def _windows(self) -> list[tuple[str, int, int]]:
        """Per usable bucket: (label, lowest, highest) optimal length allowed."""
        out = []
        for b in self.buckets:
            lo = max(b.lo, self.min_length)
            hi = self.max_length if b.hi is None else min(b.hi - 1, self.max_length)
            if lo <= hi:
                out.append((b.label, lo, hi))
        return out

    def task(self, index: int, seed: int = 0) -> SuiteTask:
        """Task ``index`` of this suite for ``seed`` (independent of every other index)."""
        rng = random.Random(f"{self.name}/{seed}/{index}")
        family = self.families[index % len(self.families)]
        windows = self._windows()
        _, lo, hi = windows[index % len(windows)]
        for attempt in range(MAX_ATTEMPTS):
            if self.distribution == "natural":
                drawn = family.draw(rng, self.max_length)
                if self.min_length <= drawn.length <= self.max_length:
                    return self._task(index, drawn)
                continue
            if self.distribution == "normal":
                target = min(self.max_length, max(self.min_length, round(rng.gauss(self.mean, self.sd))))
                lo, hi = max(self.min_length, target - 1), min(self.max_length, target + 1)
            else:
                target = rng.randint(lo, hi)
            if not family.min_length <= target <= family.max_length:
                continue
            drawn = family.draw(rng, target)
            # near the target first (lengths spread evenly over the bucket), anywhere in it later
            near = abs(drawn.length - target) <= 1 or attempt >= MAX_ATTEMPTS // 2
            if near and lo <= drawn.length <= hi:
                return self._task(index, drawn)
        raise SctError(f"suite '{self.name}': found no {family.name} task with optimal length in "
                       f"[{lo}, {hi}] after {MAX_ATTEMPTS} attempts (task {index}, seed {seed})")

    def _task(self, index: int, drawn: CertifiedTask) -> SuiteTask:
        task_id = f"{self.name}-{index:04d}"
        problem = replace(drawn.problem, name=task_id)
        return SuiteTask(task_id, index, self.name, bucket_of(drawn.length, self.buckets), replace(drawn, problem=problem))

    def tasks(self, n: int | None = None, seed: int = 0) -> Iterator[SuiteTask]:
        """Tasks ``0 .. n-1`` in order (``n`` defaults to ``default_n``)."""
        for index in range(self.default_n if n is None else n):
            yield self.task(index, seed)

    def sample(self, domain: Domain, n: int, *, seed: int = 0, **options: Any) -> Iterable[Problem]:
        """``ProblemSampler``: the problems of ``n`` tasks (options: min_length, max_length, bucket)."""
        names = {f.domain_file.removesuffix(".pddl") for f in self.families}
        if domain.name not in names:
            raise SctError(f"suite '{self.name}' samples problems of {', '.join(sorted(names))}, not of '{domain.name}'")
        suite = self.with_options(**options) if options else self
        return [t.task.problem for t in suite.tasks(n, seed) if t.task.problem.domain_name == domain.name]

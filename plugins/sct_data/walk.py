"""Problems of any domain by random walks, with optimal lengths certified by A*.

Valid initial states come from the domain itself: every state reachable from a valid
initial state is valid, so an initial state is the end of a short random walk (``scramble``
steps) from the initial state of a seed problem (one a user wrote, or one drawn by a plugin's
domain-specific generator).  A second, self-avoiding walk from there reaches an end state;
the goal is a subset of that state's fluent atoms: the atoms the walk made true
(``goal="changed"``) or all of them (``goal="complete"``).  The walk is a plan, so the goal
is reachable; the optimal length is then certified by an optimal planner (A* with LM-cut),
so a task's length bucket is exact.  The walk length adapts until the optimum is near the
target length.

ADL domains walk through the grounded task's ``apply`` (conditional effects, derived atoms
recomputed); goals and initial states hold no derived atoms.  A seed problem's goal may be a
formula: sampled goals are the walk's atoms all the same.
"""

from __future__ import annotations

import random
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.model import Condition, Domain, Problem, Task
from sct_sdk.suites import CertifiedTask, Suite

if TYPE_CHECKING:
    from sct_sdk import Sct

#: walks tried per draw while adapting the walk length to the target.
WALK_TRIES = 6


@dataclass(frozen=True)
class _Seed:
    problem: Problem
    compiled: Any  # sct_sdk.grounding.CompiledTask
    successors: Any  # sct_sdk.grounding.SuccessorGenerator
    untracked: frozenset  # initial atoms the compiled task does not track (static facts)


@dataclass(frozen=True)
class RandomWalkFamily:
    """A task family over any domain (so a ``Suite`` can aim it at lengths); ``sct`` runs the
    optimal planner that certifies each length."""

    domain: Domain
    seeds: tuple[Problem, ...]
    name: str = "random-walk"
    min_length: int = 1
    max_length: int = 60
    #: most steps of the walk that scrambles a seed problem's initial state.
    scramble: int = 10
    #: ``"changed"`` (atoms the walk made true) or ``"complete"`` (every fluent of the end state).
    goal: str = "changed"
    planner: str = "astar"
    timeout_s: float | None = 60.0
    domain_file: str = ""
    list_objects: str = "name"
    sct: "Sct" = field(kw_only=True, compare=False, repr=False)
    _cache: dict = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not self.seeds:
            raise SctError(f"domain '{self.domain.name}': random walks need at least one seed problem")
        if self.goal not in ("changed", "complete"):
            raise SctError(f"goal mode '{self.goal}' is not 'changed' or 'complete'")

    def _seed(self, i: int) -> _Seed:
        if i not in self._cache:
            from sct_sdk.grounding import SuccessorGenerator, compile_task

            problem = self.seeds[i]
            compiled = compile_task(Task(self.domain, problem))
            successors = SuccessorGenerator(compiled)
            if not successors.applicable(compiled.init):
                raise SctError(f"domain '{self.domain.name}': no action is applicable in the initial state of "
                               f"problem '{problem.name}', so no problem can be sampled from it")
            untracked = frozenset(problem.init) - compiled.fluents(compiled.init & ~compiled.derived_mask)
            untracked = frozenset(a for a in untracked if a.predicate not in self.domain.derived)
            self._cache[i] = _Seed(problem, compiled, successors, untracked)
        return self._cache[i]

    def check(self) -> None:
        """Fail early (``SctError``) when a seed problem admits no walk."""
        for i in range(len(self.seeds)):
            self._seed(i)

    def draw(self, rng: random.Random, target: int):
        """A task whose certified optimal length is near ``target``."""
        seed = self._seed(rng.randrange(len(self.seeds)))
        start = _walk(seed, seed.compiled.init, rng.randint(0, self.scramble), rng)
        steps, best, at_max = max(1, target), None, 0
        max_walk = 8 * self.max_length + 20
        for _ in range(WALK_TRIES):
            at_max += steps >= max_walk
            end = _walk(seed, start, steps, rng)
            problem = self._problem(seed, start, end)
            result = None if problem is None else self.sct.solve(
                Task(self.domain, problem), planner=self.planner, optimal=True, timeout_s=self.timeout_s)
            if result is None or not result.solved:
                steps = min(max_walk, steps + 1)
                continue
            found = CertifiedTask(self.name, problem, result.plan, f"{self.planner}-optimal")
            if best is None or abs(found.length - target) < abs(best.length - target):
                best = found
            if abs(found.length - target) <= 1:
                return found
            steps = max(1, min(max_walk, round(steps * target / max(found.length, 1)) + rng.randint(-1, 1)))
        if best is None:
            raise SctError(f"domain '{self.domain.name}': random walks of up to {steps} steps found no goal "
                           "an optimal planner could solve")
        if best.length < target - 1 and at_max >= 2:
            raise SctError(f"domain '{self.domain.name}': impossible length target: the longest optimal plan "
                           f"found by random walks of {max_walk} steps has {best.length} actions, {target} were "
                           "asked for (lower --max-length, or try --goal complete)")
        return best

    def _problem(self, seed: _Seed, start: int, end: int) -> Problem | None:
        compiled = seed.compiled
        # derived atoms (ADL) are neither stated in an initial state nor asked for by a goal: they
        # follow from the others (and the grounder's own, named '@...', belong to no problem)
        basic = ~compiled.derived_mask
        start, end = start & basic, end & basic
        goal = compiled.fluents(end) if self.goal == "complete" else compiled.fluents(end & ~start)
        if not goal or (end & ~start) == 0:
            return None  # the walk made nothing new true: the goal would hold initially
        init = seed.untracked | compiled.fluents(start)
        return Problem(name=self.name, domain_name=self.domain.name, objects=dict(seed.problem.objects),
                       init=frozenset(init), goal=Condition(positive=tuple(sorted(goal))))


def _walk(seed: _Seed, state: int, steps: int, rng: random.Random) -> int:
    """The end state of a self-avoiding random walk (a state is revisited only when every
    successor was seen); a walk into a dead end stops there."""
    compiled, seen = seed.compiled, {state}
    for _ in range(steps):
        ops = seed.successors.applicable(state)
        if not ops:
            break
        nexts = [compiled.apply(o, state) for o in ops]
        fresh = [s for s in nexts if s not in seen]
        state = rng.choice(fresh or nexts)
        seen.add(state)
    return state


@dataclass(frozen=True)
class RandomWalkSampler:
    """``ProblemSampler`` ``random-walk``: problems of any domain from seed problems, their
    lengths certified by the planners of ``sct``.

    ``sample(domain, n, seed=0, problems=[...], min_length=1, max_length=60, bucket=None,
    scramble=10, goal="changed")``: ``problems`` are the seed problems (required).  Lengths
    are balanced over the paper's buckets within ``[min_length, max_length]``.
    """

    sct: "Sct" = field(compare=False, repr=False)
    name: str = "random-walk"

    def sample(self, domain: Domain, n: int, *, seed: int = 0, **options: Any) -> Iterable[Problem]:
        problems = tuple(options.pop("problems", ()) or ())
        lengths = {k: options.pop(k) for k in ("min_length", "max_length", "bucket") if k in options}
        family = RandomWalkFamily(domain, problems, sct=self.sct, **options)
        family.check()
        suite = Suite(f"random-walk/{domain.name}", "random walks", (family,), max_length=family.max_length)
        if lengths:
            suite = suite.with_options(**lengths)
        return [t.task.problem for t in suite.tasks(n, seed)]

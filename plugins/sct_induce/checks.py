"""Checking a candidate domain: it parses, every demonstration replays, every problem is solvable.

Each failure is a :class:`CheckError` that holds what the paper's feedback prompt needs: the
problem it happened on and the error trace.

Replay (``docs/induction.md``): the demonstration's first observed state, restricted to the
domain's predicates, is the initial state; each demonstrated action must be applicable under
the domain (the validator's verdict and unsatisfied literals are the trace); after each action
the simulated state and the next observed state must agree on the *compared* predicates, those
the domain declares and the input observes.  Predicates only the domain declares are latent:
they start false and are never compared.

Derived predicates (ADL ``:derived`` rules) are computed from the other atoms in every state,
the initial one included, and compared like the others when the input observes them: a rule
that derives what is not observed (or misses what is) fails the replay.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError
from sct_sdk.model import Domain, Plan, Task

from .demos import Demonstration, InductionInput, TestProblem
from .problems import Mismatch, build_problem, restrict

if TYPE_CHECKING:
    from sct_sdk.host import Sct

#: what the feedback prompt shows as the problem when the domain itself does not parse.
NO_PROBLEM = "none: the error is in the domain text itself"

_DOMAIN_HEADER = re.compile(r"\(\s*define\s*\(\s*domain\b", re.IGNORECASE)


@dataclass(frozen=True)
class CheckError:
    """One failed check: ``kind`` is ``parse``, ``replay``, ``solve`` or ``sample``."""

    kind: str
    problem: str | None
    message: str
    #: the problem as the feedback prompt shows it (PDDL, plus the demonstrated plan on replay).
    problem_text: str = ""

    def to_dict(self) -> dict:
        return {"kind": self.kind, "problem": self.problem, "message": self.message}


@dataclass(frozen=True)
class CheckOptions:
    """How candidate domains are checked."""

    planner: str = "gbfs"
    timeout_s: float = 10.0
    #: a registered problem sampler that draws extra problems of each candidate, how many, and
    #: its options; it also receives the test problems in the candidate's terms as ``problems``
    #: (the seeds of the ``random-walk`` sampler).
    sampler: str | None = None
    samples: int = 0
    seed: int = 0
    sampler_options: dict = field(default_factory=dict)


def domain_text_of(reply: str) -> str:
    """The domain a reply states: from its last ``(define (domain`` on, else the whole reply."""
    starts = [m.start() for m in _DOMAIN_HEADER.finditer(reply)]
    return reply[starts[-1]:] if starts else reply


def describe_problem(spec: TestProblem) -> str:
    """An input problem in PDDL atom syntax, for problems the domain cannot state."""
    objects = " ".join(f"{o} - {t}" if t else o for o, t in spec.objects.items())
    init = " ".join(str(a) for a in sorted(spec.init))
    goal = " ".join([str(a) for a in spec.goal] + [f"(not {a})" for a in spec.goal_negative])
    return f"objects: {objects}\ninit: {init}\ngoal: {goal}"


class DomainChecker:
    """Runs the checks of one induction input against candidate domains."""

    def __init__(self, sct: "Sct", source: InductionInput, options: CheckOptions = CheckOptions()):
        self.sct = sct
        self.source = source
        self.options = options
        #: every demonstrated action: they type the objects the input leaves untyped.
        self._actions = tuple(step for d in source.demonstrations for step in d.actions)

    def parse(self, text: str, filename: str) -> Domain | CheckError:
        """The parsed domain, or the parse error (``file:line:col: what``)."""
        if not text.strip():
            return CheckError("parse", None, f"{filename}:1:1: the reply is empty: "
                              "it holds no (define (domain ...) ...) form", NO_PROBLEM)
        try:
            return self.sct.parse_domain(text, filename)
        except SctError as exc:
            return CheckError("parse", None, str(exc), NO_PROBLEM)

    def check(self, domain: Domain) -> list[CheckError]:
        """Every replay failure, then every problem that cannot be stated or solved.

        A demonstration that replays is a plan for its own task, so the planner runs only on
        the extra problems and the sampled ones.  Problems are sampled only from a domain that
        replays every demonstration: a random walk's problems are solvable in the domain it
        walked, so sampling mainly catches domains nothing can be sampled from, and gives
        pruning more initial states to compare behaviour on.
        """
        errors = [e for e in (self.replay(domain, d) for d in self.source.demonstrations) if e is not None]
        problems = list(self.source.problems)
        if self.options.sampler and self.options.samples > 0 and not errors:
            sampled = self.sample(domain)
            if isinstance(sampled, CheckError):
                errors.append(sampled)
            else:
                problems.extend(sampled)
        errors += [e for e in (self.solve(domain, p) for p in problems) if e is not None]
        return errors

    def replay(self, domain: Domain, demo: Demonstration) -> CheckError | None:
        """``None`` when ``demo`` replays under ``domain``, else where and how it fails."""
        spec = demo.as_problem()
        try:
            problem = build_problem(domain, spec, self._actions)
        except Mismatch as exc:
            return CheckError("replay", demo.name, f"demonstration '{demo.name}': {exc}", describe_problem(spec))
        task = Task(domain, problem)
        shown = self._problem_text(task) + "\n\nDemonstrated plan:\n" + "\n".join(str(s) for s in demo.actions)
        try:
            result = self.sct.validate(task, Plan(demo.actions))
        except SctError as exc:
            return CheckError("replay", demo.name, f"demonstration '{demo.name}': {exc}", shown)
        n = len(demo.actions)
        compared = [p for p in domain.predicates if p in self.source.vocabulary]
        # the validator's states hold the basic atoms; derived ones (ADL) are computed to compare them
        complete = _with_derived(task)
        try:
            if domain.derived:
                derived = [p for p in compared if p in domain.derived]
                predicted = restrict(complete(result.states[0]), derived)
                observed = restrict(demo.states[0], derived)
                if predicted != observed:
                    message = (f"demonstration '{demo.name}' does not replay: the domain's derived-predicate rules "
                               f"do not give the observed initial state: the domain {_difference(predicted, observed)}")
                    return CheckError("replay", demo.name, message, shown)
            for i in range(result.executed):
                predicted = restrict(complete(result.states[i + 1]), compared)
                observed = restrict(demo.states[i + 1], compared)
                if predicted != observed:
                    message = (f"demonstration '{demo.name}' does not replay: after step {i + 1} of {n}, "
                               f"{demo.actions[i]}, the domain {_difference(predicted, observed)}")
                    return CheckError("replay", demo.name, message, shown)
        except SctError as exc:  # e.g. derived predicates that depend on their own negation
            return CheckError("replay", demo.name, f"demonstration '{demo.name}': {exc}", shown)
        failure = result.first_failure
        if failure is not None:
            before = _atoms(result.states[failure.index])
            message = (f"demonstration '{demo.name}' does not replay: step {failure.index + 1} of {n}, "
                       f"{failure.action}: {failure.reason}\nstate before the step: {before}")
            return CheckError("replay", demo.name, message, shown)
        return None

    def problem(self, domain: Domain, spec: TestProblem) -> Task:
        """``spec`` stated in ``domain`` (the demonstrated actions type untyped objects); raises ``Mismatch``."""
        return Task(domain, build_problem(domain, spec, self._actions))

    def solve(self, domain: Domain, spec: TestProblem) -> CheckError | None:
        """``None`` when the planner solves ``spec`` under ``domain``."""
        try:
            task = self.problem(domain, spec)
        except Mismatch as exc:
            return CheckError("solve", spec.name, f"problem '{spec.name}': {exc}", describe_problem(spec))
        planner = self.options.planner
        try:
            result = self.sct.solve(task, planner, timeout_s=self.options.timeout_s)
        except SctError as exc:
            return CheckError("solve", spec.name, f"problem '{spec.name}': {exc}", self._problem_text(task))
        if result.solved:
            return None
        why = f": {result.message}" if result.message else ""
        message = (f"problem '{spec.name}': the planner '{planner}' found no plan "
                   f"(status {result.status.value}{why}; {result.expanded} states expanded)")
        return CheckError("solve", spec.name, message, self._problem_text(task))

    def sample(self, domain: Domain) -> list[TestProblem] | CheckError:
        """Problems the configured sampler draws from ``domain``, seeded with the test problems."""
        seeds = []
        for spec in self.source.test_problems():
            try:
                seeds.append(self.problem(domain, spec).problem)
            except Mismatch:
                continue
        try:
            sampler = self.sct.problem_samplers.get(self.options.sampler)
            problems = list(sampler.sample(domain, self.options.samples, seed=self.options.seed,
                                           problems=seeds, **self.options.sampler_options))
        except SctError as exc:
            return CheckError("sample", None, f"the problem sampler '{self.options.sampler}' failed: {exc}",
                              "none: no problem could be sampled")
        return [TestProblem(f"sampled-{i + 1}", {**p.objects}, p.init, p.goal.positive, p.goal.negative)
                for i, p in enumerate(problems)]

    def _problem_text(self, task: Task) -> str:
        return self.sct.write_problem(task.problem, task.domain)


def _atoms(atoms) -> str:
    return " ".join(str(a) for a in sorted(atoms))


def _difference(predicted, observed) -> str:
    parts = []
    if predicted - observed:
        parts.append(f"makes true {_atoms(predicted - observed)}, which is not observed")
    if observed - predicted:
        parts.append(f"misses the observed {_atoms(observed - predicted)}")
    return " and ".join(parts)


def _with_derived(task: Task):
    """``state -> state`` with the derived atoms of ``task``'s domain added (the identity
    for a domain without ``:derived`` rules)."""
    if not task.domain.axioms:
        return lambda state: state
    from sct_sdk.formulas import ObjectIndex, derive

    objects_of = ObjectIndex.of(task)
    return lambda state: derive(state, task.domain, objects_of)

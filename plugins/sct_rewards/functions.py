"""The reward functions, with trl's signature ``f(prompts, completions, **columns) -> list[float]``."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from functools import cached_property, lru_cache
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.model import Domain, Plan
from sct_sdk.validators import ValidationResult

from .completions import final_text, read_plan
from .lccs import lccs_ratio
from .tasks import TaskCache

if TYPE_CHECKING:
    from sct_validator import ForcedReplay, SctValidator

    from sct_sdk.host import Sct

#: parsed plans kept per ``DomainRewards``: trl calls every reward function on the same batch.
PLAN_CACHE_SIZE = 8192

#: the paper's constraint weight (App. "Training Implementation Details").
PAPER_LAMBDA = 0.5


def forced_cost(replay: ForcedReplay, lam: float) -> float:
    """C of a forced execution: ``sum_t 1[prec(a_t) not in X_t] + lam * 1[not valid(X_t+1)]``; a
    step whose preconditions fail costs 1, a step that names nothing of the domain ``1 + lam``."""
    return replay.violated + (1.0 + lam) * replay.outside


def _column(columns: Mapping[str, Any], name: str, n: int) -> list:
    values = columns.get(name)
    if values is None:
        raise SctError(
            f"the reward needs the dataset column '{name}' (see docs/data.md)"
        )
    if len(values) != n:
        raise SctError(f"column '{name}' has {len(values)} values for {n} completions")
    return list(values)


class DomainRewards:
    """The paper's reward signals from the domain, computed by the registered validator ``sct``.

    Rows are identified by the dataset columns ``domain`` and ``problem_pddl`` (optionally
    ``domain_pddl``); ``lccs_reward`` and the cost of an unparsable completion also read
    ``plan`` (the reference plan).  Each task is parsed once per distinct problem.
    """

    def __init__(
        self,
        sct: Sct,
        lam: float = PAPER_LAMBDA,
        domains: Mapping[str, Domain] | None = None,
    ):
        self.sct = sct
        self.lam = lam
        self.tasks = TaskCache(sct, domains)
        self._plan = lru_cache(maxsize=PLAN_CACHE_SIZE)(self._read_plan)

    def functions(self) -> list[Callable[..., list[float]]]:
        return [
            self.goal_fraction_reward,
            self.success_reward,
            self.constraint_cost,
            self.lccs_reward,
        ]

    @cached_property
    def validator(self) -> SctValidator:
        """The built-in validator: it compiles each task once, for as long as the task lives."""
        return self.sct.validators.get("sct")

    # --- per completion ---------------------------------------------------------------------
    def _plans(self, completions: Sequence[Any], columns: Mapping[str, Any]):
        """``(task, plan or None)`` per completion."""
        n = len(completions)
        domains, problems = (
            _column(columns, "domain", n),
            _column(columns, "problem_pddl", n),
        )
        domain_pddl = (
            _column(columns, "domain_pddl", n)
            if "domain_pddl" in columns
            else [None] * n
        )
        for completion, domain, problem, source in zip(
            completions, domains, problems, domain_pddl
        ):
            task = self.tasks.task(domain, problem, source)
            final = final_text(completion)
            yield (
                task,
                None if final is None else self._plan(domain, problem, source, final),
            )

    def _read_plan(
        self, domain: str, problem: str, source: str | None, final: str
    ) -> Plan | None:
        return read_plan(self.sct, final, self.tasks.task(domain, problem, source))

    def _results(self, completions, columns) -> list[ValidationResult | None]:
        return [
            None if plan is None else self.validator.validate(task, plan)
            for task, plan in self._plans(completions, columns)
        ]

    # --- trl reward functions -----------------------------------------------------------------
    def goal_fraction_reward(
        self, prompts: Sequence[Any], completions: Sequence[Any], **columns: Any
    ) -> list[float]:
        """R: share of goal literals that hold in the state before the first invalid step (0 when
        no plan can be read)."""
        return [
            0.0 if r is None else r.goal_fraction
            for r in self._results(completions, columns)
        ]

    def success_reward(
        self, prompts: Sequence[Any], completions: Sequence[Any], **columns: Any
    ) -> list[float]:
        """1.0 when every step is valid and the goal holds at the end, else 0.0."""
        return [
            1.0 if r is not None and r.success else 0.0
            for r in self._results(completions, columns)
        ]

    def constraint_cost(
        self, prompts: Sequence[Any], completions: Sequence[Any], **columns: Any
    ) -> list[float]:
        """C summed over every step (forced execution); an unparsable completion costs
        ``(1 + lam) * max(1, len(reference plan))``, or ``1 + lam`` without a ``plan`` column."""
        n = len(completions)
        references = _column(columns, "plan", n) if "plan" in columns else None
        out = []
        for i, (task, plan) in enumerate(self._plans(completions, columns)):
            if plan is None:
                steps = (
                    len(self.tasks.reference(references[i]))
                    if references is not None
                    else 0
                )
                out.append((1.0 + self.lam) * max(1, steps))
            else:
                out.append(forced_cost(self.validator.replay(task, plan), self.lam))
        return out

    def lccs_reward(
        self, prompts: Sequence[Any], completions: Sequence[Any], **columns: Any
    ) -> list[float]:
        """Longest contiguous common subsequence with the reference plan, over its length."""
        n = len(completions)
        references = _column(columns, "plan", n)
        return [
            0.0
            if plan is None
            else lccs_ratio(plan.steps, self.tasks.reference(references[i]).steps)
            for i, (_, plan) in enumerate(self._plans(completions, columns))
        ]

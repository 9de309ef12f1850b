"""The ``llm`` CoT writer: the paper's CoT-generation prompts sent to a language model.

Each of ``samples`` replies is read with the paper's ``<REASON>`` rule (last match); the plan
it states is its ``<FINAL>`` (inside the reason, else anywhere in the reply), else the last
list-format plan restated in the reason; plans are read by the installed plan readers
(``Sct.parse_plan``: list format with bare or integer object names, IPC lines).  A sample is
kept only when that plan validates (every step applicable, goal reached).  The kept samples
vote on the plan; the plan with the most votes wins (ties: the shorter plan, then the earlier
sample) and the first sample that stated it gives the CoT.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from sct_sdk.components import LanguageModel
from sct_sdk.errors import ConfigError, PlanFormatError, SctError
from sct_sdk.model import Plan, Task
from sct_sdk.planners import SearchTrace
from sct_sdk.prompts import (
    FINAL_PATTERN,
    cot_messages,
    describe_actions,
    describe_predicates,
    extract_reason,
    format_plan,
)
from sct_sdk.replies import reply_texts

from .paraphrase import paraphrase_problem

if TYPE_CHECKING:
    from sct_sdk.host import Sct

#: the paper's sampling settings (App. C): temperature 0.6, top-p 0.95.
DEFAULT_OPTIONS = {"temperature": 0.6, "top_p": 0.95}


class CotRejectedError(SctError):
    """No sampled CoT stated a valid plan; ``samples`` says why each was rejected."""

    def __init__(self, samples: "tuple[Sample, ...]"):
        self.samples = samples
        why = "; ".join(f"sample {s.index + 1}: {s.verdict}" for s in samples) or "no samples were drawn"
        super().__init__(f"no acceptable CoT among {len(samples)} sample(s): {why}")


@dataclass(frozen=True)
class Sample:
    """One model reply and what was made of it."""

    index: int
    reply: str
    reason: str | None  # the extracted <REASON> text
    plan: Plan | None  # the plan it states
    accepted: bool
    verdict: str  # "valid", or why the sample was rejected


@dataclass(frozen=True)
class LlmCotResult:
    """The chosen CoT (ending with ``<FINAL>plan</FINAL>``), its plan, and the vote."""

    text: str
    plan: Plan
    votes: int
    samples: tuple[Sample, ...]


@dataclass(frozen=True)
class LlmCotWriter:
    """Configure with a model (a registered name or a ``LanguageModel``) and the ``Sct`` it works
    for (it resolves model names, reads and validates the plans)."""

    name: str = "llm"
    model: str | LanguageModel | None = None
    samples: int = 3
    validator: str = "sct"
    seed: int = 0
    #: rephrase the problem setting with the model too (built-in phrasings are always used).
    paraphrase: bool = False
    #: a worked CoT shown to the model: the paper's system prompt refers to "the EXAMPLE reasoning
    #: provided" but prints none; this text is appended to the system prompt under ``### EXAMPLE ###``.
    example: str | None = None
    options: dict = field(default_factory=lambda: dict(DEFAULT_OPTIONS), compare=False)
    sct: "Sct" = field(kw_only=True, compare=False, repr=False)

    def write(self, task: Task, plan: Plan, trace: SearchTrace | None = None) -> str:
        return self.generate(task, plan).text

    def generate(self, task: Task, plan: Plan) -> LlmCotResult:
        """Sample, check and vote; raises :class:`CotRejectedError` when no sample is acceptable."""
        if self.samples < 1:
            raise ConfigError("samples", f"must be at least 1, got {self.samples}")
        sct = self.sct
        model = self._model(sct)
        setting = paraphrase_problem(task, self.seed, model if self.paraphrase else None, **self.options)
        setting += f"\n\nPredicates: {describe_predicates(task.domain)}\nActions: {describe_actions(task.domain)}"
        messages = cot_messages(task, plan, setting)
        if self.example:
            messages[0]["content"] += f"\n\n### **EXAMPLE** ###\n{self.example}"
        replies: list[str] = []
        while len(replies) < self.samples:
            replies.extend(reply_texts(model.chat(messages, **self.options)))
        samples = tuple(self._judge(i, r, task, sct) for i, r in enumerate(replies[: self.samples]))
        return _vote(samples)

    def _model(self, sct: "Sct") -> LanguageModel:
        if self.model is None:
            raise ConfigError("model", "the 'llm' CoT writer needs a language model: a registered model name "
                                       f"(installed: {', '.join(sct.models.names()) or 'none'}) or a LanguageModel")
        return sct.models.get(self.model) if isinstance(self.model, str) else self.model

    def _judge(self, index: int, reply: str, task: Task, sct: "Sct") -> Sample:
        reason = extract_reason(reply)
        if reason is None:
            return Sample(index, reply, None, None, False, "no <REASON>...</REASON> in the reply")
        try:
            plan = stated_plan(reason, reply, task, sct)
        except PlanFormatError as exc:
            return Sample(index, reply, reason, None, False, f"unreadable plan: {exc}")
        if plan is None:
            return Sample(index, reply, reason, None, False, "states no plan (no <FINAL>, no list-format plan)")
        result = sct.validate(task, plan, self.validator)
        if not result.valid:
            return Sample(index, reply, reason, plan, False, f"invalid plan: {result.first_failure.reason}")
        if not result.goal_reached:
            missing = " ".join(result.missing_goals)
            return Sample(index, reply, reason, plan, False, f"plan does not reach the goal: {missing} missing")
        return Sample(index, reply, reason, plan, True, "valid")


def stated_plan(reason: str, reply: str, task: Task, sct: "Sct") -> Plan | None:
    """The plan a CoT states: its ``<FINAL>``, else the reply's, else the last list of steps
    in the reason that names only domain actions (so restated states are not taken for plans)."""
    for text in (reason, reply):
        matches = FINAL_PATTERN.findall(text)
        if matches:
            return sct.parse_plan(matches[-1], task)
    actions = {a.lower() for a in task.domain.actions}
    for candidate in reversed(_nested_lists(reason)):
        try:
            plan = sct.parse_plan(candidate, task)
        except PlanFormatError:
            continue
        if len(plan) and all(step.name.lower() in actions for step in plan):
            return plan
    return None


def _nested_lists(text: str) -> list[str]:
    """Every bracketed span of ``text`` that opens with ``[[``, outermost only, in order."""
    spans, depth, start = [], 0, 0
    for i, char in enumerate(text):
        if char == "[":
            if depth == 0:
                start = i
            depth += 1
        elif char == "]" and depth:
            depth -= 1
            if depth == 0 and text[start + 1:i].lstrip().startswith("["):
                spans.append(text[start:i + 1])
    return spans


def _vote(samples: tuple[Sample, ...]) -> LlmCotResult:
    accepted = [s for s in samples if s.accepted]
    if not accepted:
        raise CotRejectedError(samples)
    votes = Counter(_plan_key(s.plan) for s in accepted)
    first: dict[tuple, Sample] = {}
    for s in accepted:
        first.setdefault(_plan_key(s.plan), s)
    winner = min(first.values(), key=lambda s: (-votes[_plan_key(s.plan)], len(s.plan), s.index))
    text = winner.reason.strip()
    if not FINAL_PATTERN.search(text):
        text += f"\n\n<FINAL>{format_plan(winner.plan)}</FINAL>"
    return LlmCotResult(text, winner.plan, votes[_plan_key(winner.plan)], samples)


def _plan_key(plan: Plan) -> tuple:
    """Plans that differ only in letter case are the same plan."""
    return tuple((s.name.lower(), tuple(a.lower() for a in s.args)) for s in plan)

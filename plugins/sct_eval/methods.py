"""The inference methods of the paper's baselines: direct answers, Prompt-CoT, majority voting.

- ``direct``: the paper's evaluation prompt, one sample.
- ``prompt-cot``: the same prompt with ``COT_INSTRUCTION`` appended to the user message (the
  paper's Prompt-CoT baseline "injects explicit reasoning prompts to guide multi-step
  planning"; its exact words are not published, these are sct's), one sample.
- ``majority-vote``: the evaluation prompt, ``k`` samples; the plans read from them vote
  (self-consistency).  Plans are compared after normalisation (lower-case names, integers
  resolved to objects), so ``[[unstack, 3, 7, 0]]`` and ``(unstack b3 b7 r0)`` are one plan.
  The plan with most votes wins; a tie goes to the plan sampled first.  Samples without a plan
  do not vote; when no sample has one, the most frequent failure category is the verdict (a
  tie again goes to the earliest sample).  The validator is never consulted for the vote.
- ``tool-critique``: the evaluation prompt and one tool, the task's ``check_plan(plan)``; the
  model may check drafts and revise them within the loop's limits (``sct_eval.critique``); its
  last answer is scored.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass

from sct_sdk.errors import SctError
from sct_sdk.model import Plan, Task
from sct_sdk.prompts import DEFAULT_PROMPT_STYLE, task_messages

#: Appended (after a blank line) to the evaluation user prompt by ``prompt-cot``.
COT_INSTRUCTION = (
    "### **Reasoning** ###: Think step by step before you give the plan. Start from the initial state "
    "and choose one action at a time: check that every precondition of the action holds in the current "
    "state, apply its effects to get the next state, and continue until every goal predicate holds. "
    "After your reasoning, output the final plan inside <FINAL> ... </FINAL>."
)

METHODS = ("direct", "prompt-cot", "majority-vote", "tool-critique")

#: Sampling temperature when the user gives none: greedy for one sample, diverse for voting.
DEFAULT_TEMPERATURE = {"direct": 0.0, "prompt-cot": 0.0, "majority-vote": 0.7, "tool-critique": 0.0}


@dataclass(frozen=True)
class Method:
    """How a task is put to a model and how its samples become one answer."""

    name: str
    k: int = 1  # samples per task

    def __post_init__(self) -> None:
        if self.name not in METHODS:
            raise SctError(f"unknown method '{self.name}' (methods: {', '.join(METHODS)})")
        if self.k < 1:
            raise SctError(f"--k must be at least 1, not {self.k}")
        if self.name != "majority-vote" and self.k != 1:
            raise SctError(f"method '{self.name}' takes one sample; --k is for majority-vote")

    @classmethod
    def of(cls, name: str, k: int) -> "Method":
        """The method ``name``; ``k`` counts only for majority voting."""
        return cls(name, k if name == "majority-vote" else 1)

    @property
    def label(self) -> str:
        return f"majority-vote@{self.k}" if self.name == "majority-vote" else self.name

    def messages(self, task: Task, style: str = DEFAULT_PROMPT_STYLE) -> list[dict]:
        """The chat messages for ``task`` in the prompt style ``style`` (the paper's: system
        prompt and user prompt); ``prompt-cot`` appends its instruction to the last turn."""
        messages = task_messages(task, style)
        if self.name == "prompt-cot":
            user = messages[-1]
            messages[-1] = {**user, "content": f"{user['content']}\n\n{COT_INSTRUCTION}"}
        return messages


def plan_key(plan: Plan) -> tuple[tuple[str, ...], ...]:
    """The normalised form plans are compared in for the vote."""
    return tuple((step.name.lower(), *(a.lower() for a in step.args)) for step in plan)


def vote(plans: list[Plan | None]) -> int | None:
    """Index of the sample whose plan wins the vote (first of the winning plan), or ``None``."""
    keys = [plan_key(p) if p is not None else None for p in plans]
    counts = Counter(k for k in keys if k is not None)
    if not counts:
        return None
    best = max(counts.values())
    return next(i for i, k in enumerate(keys) if k is not None and counts[k] == best)


def most_common_category(categories: list[str]) -> int:
    """Index of the first sample of the most frequent category (ties: the earliest)."""
    counts = Counter(categories)
    best = max(counts.values())
    return next(i for i, c in enumerate(categories) if counts[c] == best)

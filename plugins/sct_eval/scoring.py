"""Score one model completion: extract the last ``<FINAL>``, read the plan, validate it.

Every completion ends in exactly one verdict.  A success, or one failure category:

- ``no-final``: no ``<FINAL>...</FINAL>`` pair in the completion (the paper's extraction
  rule: the last match, no nested opening tag);
- ``unparsable``: the text inside it is neither a list-format plan nor IPC/PDDL syntax;
- ``invalid-step``: a step cannot be applied (unknown action or object, wrong arity, type,
  unsatisfied precondition);
- ``goal-not-reached``: every step applies but the goal does not hold at the end;
- ``model-error``: the model call raised, timed out or returned no usable message.

Without a plan (``no-final``, ``unparsable``, ``model-error``) nothing is executed and the
progress score and goal fraction are 0.0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError, clip
from sct_sdk.listformat import extract_final, format_plan
from sct_sdk.model import Plan, Task

if TYPE_CHECKING:
    from sct_sdk import Sct

NO_FINAL = "no-final"
UNPARSABLE = "unparsable"
INVALID_STEP = "invalid-step"
GOAL_NOT_REACHED = "goal-not-reached"
MODEL_ERROR = "model-error"

#: Every failure category, in the order tables list them.
FAILURE_CATEGORIES = (NO_FINAL, UNPARSABLE, INVALID_STEP, GOAL_NOT_REACHED, MODEL_ERROR)


@dataclass(frozen=True)
class Verdict:
    """What one completion is worth."""

    success: bool
    category: str | None  # ``None`` for a success, else one of ``FAILURE_CATEGORIES``
    progress_score: float
    goal_fraction: float
    final: str | None = None  # the text inside the last <FINAL>
    plan: Plan | None = None  # the plan read from it
    first_failure: dict | None = None
    detail: str | None = None  # why: the parse error, the failing step, the model error

    def to_dict(self) -> dict[str, Any]:
        return {
            "success": self.success,
            "category": self.category,
            "progress_score": self.progress_score,
            "goal_fraction": self.goal_fraction,
            "final": self.final,
            "plan": format_plan(self.plan) if self.plan is not None else None,
            "plan_length": len(self.plan) if self.plan is not None else None,
            "first_failure": self.first_failure,
            "detail": self.detail,
        }


def failed(category: str, detail: str | None = None, final: str | None = None) -> Verdict:
    """A verdict for a completion that yields no plan to execute."""
    return Verdict(False, category, 0.0, 0.0, final=final, detail=detail)


def read_final_plan(sct: "Sct", completion: str, task: Task) -> Verdict | tuple[str, Plan]:
    """``(final text, plan)`` from a completion, or the failure verdict when there is none."""
    final = extract_final(completion)
    if final is None:
        return failed(NO_FINAL, "the completion holds no <FINAL>...</FINAL>")
    try:
        return final, sct.parse_plan(final, task)
    except SctError as exc:
        return failed(UNPARSABLE, str(exc), final)


def judge_plan(sct: "Sct", task: Task, final: str, plan: Plan) -> Verdict:
    """Validate ``plan`` on ``task`` and classify the outcome."""
    result = sct.validate(task, plan)
    failure = result.first_failure
    if result.success:
        category, detail = None, None
    elif failure is not None:
        category, detail = INVALID_STEP, f"step {failure.index + 1} {clip(str(failure.action))}: {failure.reason}"
    else:
        category, detail = GOAL_NOT_REACHED, "goal literals not reached: " + " ".join(result.missing_goals)
    return Verdict(
        success=result.success,
        category=category,
        progress_score=result.progress_score,
        goal_fraction=result.goal_fraction,
        final=final,
        plan=plan,
        first_failure=failure.to_dict() if failure is not None else None,
        detail=detail,
    )


def score_completion(sct: "Sct", completion: str, task: Task) -> Verdict:
    """The verdict on one completion for ``task``."""
    read = read_final_plan(sct, completion, task)
    if isinstance(read, Verdict):
        return read
    return judge_plan(sct, task, *read)

"""The ``tool-critique`` method: each task is a tool loop in which the model may check drafts.

The conversation starts from the method's evaluation messages; the one tool is the task's
``check_plan(plan)`` (``sct_sdk.agent.check_plan_tool``: the validator's verdict on a draft, the
first failing step and its unsatisfied preconditions, or the goals still missing).  The loop is
``sct_tools.run_agent`` under ``AgentLimits`` (tool calls, rounds, and the completion-token
budget of the whole conversation, which is the evaluation's ``max_tokens``); its last answer is
scored as any completion is.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any

from sct_sdk.agent import check_plan_tool
from sct_sdk.model import Task
from sct_tools import AgentLimits, run_agent

from .calls import Reply

if TYPE_CHECKING:
    from sct_sdk import Sct


def critique_tools_schema() -> list[dict[str, Any]]:
    """The tool schemas every tool-critique conversation is given (part of its prompt digest)."""
    return [check_plan_tool(lambda plan: None).openai_schema()]  # type: ignore[arg-type, return-value]


class CritiqueModel:
    """``model`` behind the tool loop: ``chat(messages, task=..., max_tokens=..., **options)`` runs
    one whole conversation for ``task`` and returns its ``Reply`` (with the loop's ``agent`` record)."""

    def __init__(self, sct: "Sct", model: Any, limits: AgentLimits):
        self.sct, self.model, self.limits = sct, model, limits
        self.name = getattr(model, "name", type(model).__name__)
        self.max_concurrency = getattr(model, "max_concurrency", None)

    def chat(self, messages: list[dict], *, task: Task, max_tokens: int, **options: Any) -> Reply:
        tool = check_plan_tool(lambda plan: self.sct.validate(task, self.sct.parse_plan(plan, task)))
        run = run_agent(self.model, messages, [tool], replace(self.limits, max_tokens=max_tokens), **options)
        return Reply(
            run.content, completion_tokens=run.completion_tokens, prompt_tokens=run.prompt_tokens,
            finish_reason=run.finish_reason,
            agent={"rounds": run.rounds, "stopped": run.stopped, "agent_error": run.error,
                   "tool_calls": [call.to_json() for call in run.tool_calls]},
        )

"""Tool-critique traces (``--cot tool-critique``): conversations that teach the check-and-fix loop.

Each row's assistant drafts a plan and checks it with the task's ``check_plan`` tool (the call
the evaluation's ``tool-critique`` method offers, ``sct_sdk.agent.check_plan_tool``), reads the
validator's verdict as the tool's result, and gives the final plan:

    user       the task, in the build's prompt style
    assistant  tool call check_plan({"plan": DRAFT})          (no text)
    tool       the verdict: valid, first failure with its unsatisfied preconditions, missing goals, ...
    assistant  <FINAL>PLAN</FINAL>

A share ``WRONG_DRAFTS`` of the drafts is the target plan mutated so that it fails (two steps
swapped, a step dropped or repeated: the errors small models make), the others are the target
itself, so the model learns both to trust a passing check and to fix a failing one.  The
mutation is drawn from the row's seed: a rebuild writes the same rows.  Rows carry the tool
schemas in ``tools`` (JSON), which chat templates render and trl's SFT reads.
"""

from __future__ import annotations

import json
import random
from typing import TYPE_CHECKING, Any

from sct_sdk.agent import check_plan_tool
from sct_sdk.listformat import format_plan
from sct_sdk.model import Plan, Task
from sct_sdk.prompts import task_names

if TYPE_CHECKING:
    from sct_sdk import Sct

#: the ``cot`` value of critique traces
CRITIQUE_COT = "tool-critique"
#: the share of drafts that are wrong
WRONG_DRAFTS = 0.5
#: mutations tried before a draft is left right (a plan whose every mutation still succeeds)
ATTEMPTS = 20


def mutated(plan: Plan, rng: random.Random, succeeds) -> Plan | None:
    """A variant of ``plan`` that ``succeeds`` rejects: two steps swapped, one dropped or one
    repeated; ``None`` when ``ATTEMPTS`` draws all still succeed."""
    steps = list(plan.steps)
    for _ in range(ATTEMPTS):
        kind = rng.choice(("swap", "drop", "repeat") if len(steps) > 1 else ("drop", "repeat"))
        candidate = list(steps)
        if kind == "swap":
            i, j = sorted(rng.sample(range(len(steps)), 2))
            candidate[i], candidate[j] = candidate[j], candidate[i]
        elif kind == "drop":
            del candidate[rng.randrange(len(steps))]
        else:
            i = rng.randrange(len(steps))
            candidate.insert(i, steps[i])
        draft = Plan(tuple(candidate))
        if not succeeds(draft):
            return draft
    return None


def critique_messages(sct: "Sct", task: Task, plan: Plan, prompt: list[dict[str, Any]],
                      seed: str) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """The conversation of one row (``prompt`` first) and the tool schemas it was written with."""
    rng = random.Random(f"critique/{seed}")
    names = task_names(task)
    draft = plan
    if rng.random() < WRONG_DRAFTS:
        draft = mutated(plan, rng, lambda p: sct.validate(task, p).success) or plan
    tool = check_plan_tool(lambda text: sct.validate(task, sct.parse_plan(text, task)))
    arguments = json.dumps({"plan": format_plan(draft, names)})
    result = tool.invoke(arguments)
    messages = [
        *prompt,
        {"role": "assistant", "content": "", "tool_calls": [
            {"id": "call_0", "type": "function", "function": {"name": tool.name, "arguments": arguments}}]},
        {"role": "tool", "tool_call_id": "call_0", "name": tool.name, "content": result.text()},
        {"role": "assistant", "content": f"<FINAL>{format_plan(plan, names)}</FINAL>"},
    ]
    return messages, [tool.openai_schema()]

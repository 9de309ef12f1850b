"""One result record per (model, method, suite, task): what was asked, answered and judged.

Records are the rows of ``results.jsonl`` (an ``sct_sdk.resultlog.ResultLog``).  Their fields:

``id`` (``model_key|method_label|suite|task``), ``model`` (the model string as given),
``model_name``, ``method``, ``method_label`` (``majority-vote@K`` for voting), ``k``,
``suite``, ``task``, ``index``, ``bucket``, ``optimal_length``, ``seed``, ``settings`` (``max_tokens``, ``temperature``), ``prompt_sha1``;
the answer: ``completion``, ``finish_reason``, ``completion_tokens`` (summed over all samples),
``prompt_tokens``, ``latency_s``, ``error``; the verdict: ``success``, ``category``,
``progress_score``, ``goal_fraction``, ``final`` (text in the last ``<FINAL>``), ``plan``
(list format), ``plan_length``, ``first_failure``, ``detail``; for majority voting also
``votes`` (samples behind the chosen plan) and ``samples`` (each sample's completion, tokens,
error, category, success and plan); for ``tool-critique`` also ``rounds`` (model requests),
``stopped`` (why the loop ended: ``sct_tools.STOPS``), ``agent_error`` (a later request that failed), and
``tool_calls`` (each: ``round``, ``name``, ``arguments`` as written, ``ok``, ``result`` or
``error``, ``latency_s``); its tokens are summed over the conversation.
"""

from __future__ import annotations

import hashlib
import json
import re
from typing import TYPE_CHECKING, Any

from .calls import Reply
from .methods import Method, most_common_category, plan_key, vote
from .scoring import MODEL_ERROR, Verdict, failed, score_completion
from .sources import EvalTask

if TYPE_CHECKING:
    from sct_sdk import Sct


#: a server's address at the end of a model string: ``openai/NAME@http://127.0.0.1:8000/v1``
_ADDRESS = re.compile(r"@https?://[^@]*\Z")


def model_key(spec: str) -> str:
    """What identifies a model in a record: its string without the server's address, so that
    the same model served on another port is the same run (another model is not)."""
    return _ADDRESS.sub("", spec)


def record_id(model: str, method: Method, suite: str, task_id: str) -> str:
    return f"{model_key(model)}|{method.label}|{suite}|{task_id}"


def prompt_digest(messages: list[dict], tools: list[dict] | None = None) -> str:
    """A fingerprint of the prompt (and of the tools offered with it): a resumed run must be asking
    the same question."""
    asked: object = messages if tools is None else {"messages": messages, "tools": tools}
    return hashlib.sha1(json.dumps(asked, sort_keys=True).encode("utf-8")).hexdigest()


def judge_reply(sct: "Sct", reply: Reply, task: EvalTask) -> Verdict:
    if reply.error is not None:
        return failed(MODEL_ERROR, reply.error)
    return score_completion(sct, reply.content or "", task.task)


def _tokens(replies: list[Reply], name: str) -> int | None:
    counts = [getattr(r, name) for r in replies if getattr(r, name) is not None]
    return sum(counts) if counts else None


def make_record(sct: "Sct", *, model: str, model_name: str, method: Method, task: EvalTask,
                settings: dict[str, Any], digest: str, replies: list[Reply]) -> dict[str, Any]:
    """The record of one task from its samples' replies (one for direct and Prompt-CoT)."""
    verdicts = [judge_reply(sct, r, task) for r in replies]
    chosen = 0
    extra: dict[str, Any] = {}
    if method.name == "majority-vote":
        winner = vote([v.plan for v in verdicts])
        chosen = winner if winner is not None else most_common_category([v.category or "" for v in verdicts])
        key = plan_key(verdicts[chosen].plan) if verdicts[chosen].plan is not None else None
        extra = {
            "votes": sum(1 for v in verdicts if v.plan is not None and plan_key(v.plan) == key),
            "samples": [
                {"completion": r.content, "completion_tokens": r.completion_tokens, "finish_reason": r.finish_reason,
                 "error": r.error, "category": v.category, "success": v.success, "plan": v.to_dict()["plan"]}
                for r, v in zip(replies, verdicts)
            ],
        }
    reply, verdict = replies[chosen], verdicts[chosen]
    if reply.agent is not None:
        extra = {**extra, **reply.agent}
    return {
        "id": record_id(model, method, task.suite, task.id),
        "model": model,
        "model_name": model_name,
        "method": method.name,
        "method_label": method.label,
        "k": method.k,
        "suite": task.suite,
        "task": task.id,
        "index": task.index,
        "bucket": task.bucket,
        "optimal_length": task.optimal_length,
        "seed": task.seed,
        "settings": settings,
        "prompt_sha1": digest,
        "completion": reply.content,
        "finish_reason": reply.finish_reason,
        "completion_tokens": _tokens(replies, "completion_tokens"),
        "prompt_tokens": _tokens(replies, "prompt_tokens"),
        "latency_s": round(max(r.latency_s for r in replies), 3),
        "error": reply.error,
        **verdict.to_dict(),
        **extra,
    }

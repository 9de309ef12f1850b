"""Aggregate result records: per run (model + method), per suite, per length bucket, overall.

For a set of records:

- ``success_rate``: successes / tasks (the paper's planning success rate);
- ``progress_score``: the mean progress score (0.0 for a task without a plan to execute);
- ``mean_completion_tokens``: mean completion tokens per task, over the tasks whose model
  reported a count (majority voting counts the tokens of all its samples: its cost per plan);
- ``failures``: tasks per failure category;
- ``mean_tool_calls``: tool calls per task of the records that ran a tool loop (``tool-critique``),
  else ``None``;
- ``model_errors`` (per run): up to three distinct messages of the calls that failed.

"Overall" pools every task of the run's suites, as the paper's Overall column does.
"""

from __future__ import annotations

from typing import Any, Iterable

from .scoring import FAILURE_CATEGORIES, MODEL_ERROR

#: The paper's length buckets, in order; other labels follow, sorted.
BUCKET_ORDER = ("0-10", "10-20", "20-30", "30+")


def stats(records: list[dict]) -> dict[str, Any]:
    """The metrics of a set of records."""
    n = len(records)
    tokens = [r["completion_tokens"] for r in records if r.get("completion_tokens") is not None]
    looped = [r for r in records if "tool_calls" in r]
    failures = {c: 0 for c in FAILURE_CATEGORIES}
    for r in records:
        if r["category"] is not None:
            failures[r["category"]] = failures.get(r["category"], 0) + 1
    successes = sum(1 for r in records if r["success"])
    return {
        "n": n,
        "successes": successes,
        "success_rate": successes / n if n else 0.0,
        "progress_score": sum(r["progress_score"] for r in records) / n if n else 0.0,
        "mean_completion_tokens": sum(tokens) / len(tokens) if tokens else None,
        "mean_tool_calls": sum(len(r["tool_calls"]) for r in looped) / len(looped) if looped else None,
        "failures": failures,
    }


def bucket_order(labels: Iterable[str]) -> list[str]:
    labels = set(labels)
    return [b for b in BUCKET_ORDER if b in labels] + sorted(labels - set(BUCKET_ORDER))


def _by_bucket(records: list[dict]) -> dict[str, dict]:
    out = {}
    for bucket in bucket_order(r["bucket"] for r in records):
        chosen = [r for r in records if r["bucket"] == bucket]
        s = stats(chosen)
        out[bucket] = {key: s[key] for key in ("n", "successes", "success_rate", "progress_score")}
    return out


def summarize(records: list[dict], runs: list[tuple[str, str, str]], suites: list[str]) -> dict[str, Any]:
    """The summary of ``records`` for ``runs`` (``(label, model, method_label)``) over ``suites``."""
    out_runs = []
    for label, model, method in runs:
        mine = [r for r in records if r["model"] == model and r["method_label"] == method]
        per_suite = {}
        for suite in suites:
            chosen = [r for r in mine if r["suite"] == suite]
            if chosen:
                per_suite[suite] = {**stats(chosen), "buckets": _by_bucket(chosen)}
        out_runs.append({
            "label": label, "model": model, "method": method,
            "suites": per_suite,
            "overall": {**stats(mine), "buckets": _by_bucket(mine)},
            "model_errors": list(dict.fromkeys(r["detail"] for r in mine if r["category"] == MODEL_ERROR))[:3],
        })
    return {
        "suites": suites,
        "buckets": bucket_order(r["bucket"] for r in records),
        "categories": list(FAILURE_CATEGORIES),
        "runs": out_runs,
    }


CSV_FIELDS = ("label", "model", "method", "suite", "bucket", "n", "successes", "success_rate", "progress_score",
              "mean_completion_tokens", "mean_tool_calls", *FAILURE_CATEGORIES)


def csv_rows(summary: dict[str, Any]) -> list[dict[str, Any]]:
    """Long-form rows: per run, each suite and ``overall``, the whole (``bucket`` ``all``) and each bucket."""
    rows = []
    for run in summary["runs"]:
        scopes = [*run["suites"].items(), ("overall", run["overall"])]
        for suite, s in scopes:
            base = {"label": run["label"], "model": run["model"], "method": run["method"], "suite": suite}
            rows.append({**base, "bucket": "all", **{k: s[k] for k in ("n", "successes", "success_rate",
                                                                          "progress_score", "mean_completion_tokens",
                                                                          "mean_tool_calls")},
                         **s["failures"]})
            for bucket, b in s["buckets"].items():
                rows.append({**base, "bucket": bucket, **b})
    return rows

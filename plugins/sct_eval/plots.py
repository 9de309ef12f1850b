"""PNG plots of a summary (matplotlib, imported only here, with the Agg backend).

- ``success_by_bucket.png``: success rate per optimal-plan-length bucket, one bar per run,
  pooled over the suites;
- ``success_vs_tokens.png``: overall success rate against mean completion tokens per task,
  one labelled point per run (the paper's token-cost figure).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_success_by_bucket(summary: dict[str, Any], path: str | Path) -> Path:
    plt = _pyplot()
    buckets = summary["buckets"]
    runs = summary["runs"]
    fig, ax = plt.subplots(figsize=(max(6.0, 1.6 * len(buckets) + 2), 3.8), dpi=120)
    width = 0.8 / max(1, len(runs))
    for i, run in enumerate(runs):
        rates = [run["overall"]["buckets"].get(b, {}).get("success_rate", 0.0) for b in buckets]
        xs = [j + (i - (len(runs) - 1) / 2) * width for j in range(len(buckets))]
        ax.bar(xs, rates, width=width, label=run["label"])
    ax.set_xticks(range(len(buckets)), [f"{b}\n(n={_bucket_n(summary, b)})" for b in buckets])
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("optimal plan length (actions)")
    ax.set_ylabel("success rate")
    ax.set_title("Success rate by plan length, all suites")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return _save(plt, fig, path)


def _bucket_n(summary: dict[str, Any], bucket: str) -> int:
    runs = summary["runs"]
    return runs[0]["overall"]["buckets"].get(bucket, {}).get("n", 0) if runs else 0


def plot_success_vs_tokens(summary: dict[str, Any], path: str | Path) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    xs = []
    for run in summary["runs"]:
        tokens = run["overall"]["mean_completion_tokens"]
        x = 0.0 if tokens is None else tokens
        y = run["overall"]["success_rate"]
        xs.append(x)
        ax.scatter([x], [y], s=40)
        label = run["label"] if tokens is not None else f"{run['label']} (no token counts)"
        ax.annotate(label, (x, y), textcoords="offset points", xytext=(5, -12 if y > 0.9 else 5), fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_xlim(0, max(xs, default=0.0) * 1.35 or 1.0)
    ax.set_xlabel("mean completion tokens per plan")
    ax.set_ylabel("overall success rate")
    ax.set_title("Success rate against token cost")
    return _save(plt, fig, path)


def _save(plt, fig, path: str | Path) -> Path:
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path

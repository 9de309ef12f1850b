"""The report's figures: results per model and suite; training curves per stage."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .results import TrainedModel


def plot_results(runs: list[dict], suites: list[str], path: Path) -> Path:
    """Grouped bars: success rate and progress score of every model, per suite and overall."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scopes = [*suites, "overall"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    width = 0.8 / max(1, len(runs))
    for ax, metric, title in zip(axes, ("success_rate", "progress_score"), ("success rate", "progress score")):
        for i, run in enumerate(runs):
            values = [(run["overall"] if s == "overall" else run["suites"].get(s, {})).get(metric, 0.0) for s in scopes]
            ax.bar([x + i * width for x in range(len(scopes))], values, width, label=run["label"])
        ax.set_xticks([x + width * (len(runs) - 1) / 2 for x in range(len(scopes))], scopes, rotation=20, ha="right")
        ax.set_ylim(0, 1)
        ax.set_title(title)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_training(models: list["TrainedModel"], path: Path) -> Path:
    """One panel per trained model with a log: its stage's curves against the optimizer step."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .report import CURVES, DEFAULT_CURVES

    stages = [m for m in models if m.log]
    fig, axes = plt.subplots(1, max(1, len(stages)), figsize=(5 * max(1, len(stages)), 3.4), squeeze=False)
    for ax, m in zip(axes[0], stages):
        for key in CURVES.get(m.kind, DEFAULT_CURVES):
            points = [(e["step"], e[key]) for e in m.log if key in e and "step" in e]
            if points:
                ax.plot(*zip(*points), label=key, marker="." if len(points) < 30 else None)
        ax.set_title(m.label)
        ax.set_xlabel("optimizer step")
        if ax.lines:
            ax.legend(fontsize=7)
    if not stages:
        axes[0][0].text(0.5, 0.5, "no training stages", ha="center", va="center")
        axes[0][0].set_axis_off()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

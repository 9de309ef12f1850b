"""The files of a finished build: JSONL and Parquet per split, domains, a length histogram.

``train.jsonl`` / ``train.parquet`` and ``held_out.jsonl`` / ``held_out.parquet`` hold the
rows in dataset order (mix entry, then task index); ``datasets.load_dataset("json" or
"parquet", data_files=...)`` reads them, and :func:`load_dataset` does so for a build folder.
"""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from sct_sdk.errors import SctError
from sct_sdk.suites import PAPER_BUCKETS

SPLITS = ("train", "held_out")

#: the columns of a row, in file order (``domain_pddl`` only in builds with random-walk entries,
#: ``tools`` only in tool-critique builds).
COLUMNS = (
    "id", "split", "suite", "family", "domain", "bucket", "optimal_length", "certified_by", "plan_length",
    "plan_source", "plan_optimal", "init", "goal", "plan", "problem_pddl", "domain_pddl", "cot", "prompt_style", "messages",
    "tools",
)
#: the keys of a message, in file order (the last three only in tool-critique conversations)
MESSAGE_KEYS = ("role", "content", "tool_calls", "tool_call_id", "name")


def ordered_row(row: dict) -> dict:
    """``row`` with the columns (and each message's keys) in file order, whatever order a
    record read back from the log has."""
    out = {k: row[k] for k in COLUMNS if k in row}
    out["messages"] = [{k: m[k] for k in MESSAGE_KEYS if m.get(k) is not None or k == "content"} for m in row["messages"]]
    return out


def _require(module: str):
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise SctError(f"writing and reading datasets needs '{module}': pip install 'sct[data]'") from None


def write_outputs(out: Path, rows: list[dict], plot: bool = True) -> dict[str, str]:
    """Write every split that has rows; returns the paths written, by name."""
    pq = _require("pyarrow.parquet")
    pa = _require("pyarrow")
    files: dict[str, str] = {}
    for split in SPLITS:
        part = [r for r in rows if r["split"] == split]
        for old in (out / f"{split}.jsonl", out / f"{split}.parquet"):
            old.unlink(missing_ok=True)
        if not part:
            continue
        jsonl = out / f"{split}.jsonl"
        jsonl.write_text("".join(json.dumps(r, ensure_ascii=False) + "\n" for r in part), encoding="utf-8")
        parquet = out / f"{split}.parquet"
        pq.write_table(pa.Table.from_pylist(part), parquet)
        files[f"{split}.jsonl"], files[f"{split}.parquet"] = str(jsonl), str(parquet)
    if plot and rows:
        files["distribution.png"] = str(plot_distribution(rows, out / "distribution.png"))
    return files


def load_dataset(out: str | Path, format: str = "parquet"):
    """The build in folder ``out`` as a ``datasets.DatasetDict`` (``train``, ``held_out``)."""
    datasets = _require("datasets")
    files = {s: str(Path(out) / f"{s}.{format}") for s in SPLITS if (Path(out) / f"{s}.{format}").exists()}
    if not files:
        raise SctError(f"{out}: no {format} files of a dataset build")
    return datasets.load_dataset("json" if format == "jsonl" else format, data_files=files)


def counts(rows: list[dict]) -> dict[str, dict[str, int]]:
    """Per mix entry (``suite`` column): rows per bucket, per split and per plan source."""
    out: dict[str, Counter] = {}
    for r in rows:
        c = out.setdefault(r["suite"], Counter())
        c[r["bucket"]] += 1
        c[r["split"]] += 1
        c[r["plan_source"]] += 1
        c["total"] += 1
    return {name: {k: c.get(k, 0) for k in [b.label for b in PAPER_BUCKETS] + [*SPLITS, "optimal", "planner", "total"]}
            for name, c in out.items()}


def plot_distribution(rows: list[dict], path: Path) -> Path:
    """Optimal plan lengths, one stacked bar per length (one colour per mix entry), with the
    bucket boundaries dashed, like the paper's distribution figures."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    entries = list(dict.fromkeys(r["suite"] for r in rows))
    top = max(r["optimal_length"] for r in rows)
    bins = range(top + 2)
    fig, ax = plt.subplots(figsize=(7.5, 3.8), dpi=120)
    ax.hist([[r["optimal_length"] for r in rows if r["suite"] == e] for e in entries], bins=bins, stacked=True,
            label=entries, align="left", edgecolor="white", linewidth=0.3)
    for b in PAPER_BUCKETS[1:]:
        if b.lo <= top + 1:
            ax.axvline(b.lo - 0.5, color="#C44E52", linestyle="--", linewidth=1)
    per_split = Counter(r["split"] for r in rows)
    ax.set_title(f"Training data distribution (train {per_split['train']}, held out {per_split['held_out']})",
                 fontsize=9)
    ax.set_xlabel("optimal plan length (actions)")
    ax.set_ylabel("problems")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path

"""The files of an evaluation folder besides ``results.jsonl``: summary JSON and CSV, plots."""

from __future__ import annotations

import csv
import json
from pathlib import Path
from typing import TYPE_CHECKING

from .summary import CSV_FIELDS, csv_rows

if TYPE_CHECKING:
    from .runner import EvalResult


def write_outputs(result: "EvalResult", plots: bool = True) -> dict[str, Path]:
    """Write ``summary.json``, ``summary.csv`` and (``plots``) the two PNGs; returns their paths."""
    out = result.out
    files = {"results": out / "results.jsonl", "summary_json": out / "summary.json", "summary_csv": out / "summary.csv"}
    files["summary_json"].write_text(json.dumps(result.summary, indent=2) + "\n", encoding="utf-8")
    with open(files["summary_csv"], "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=CSV_FIELDS, restval="")
        writer.writeheader()
        writer.writerows(csv_rows(result.summary))
    if plots:
        from .plots import plot_success_by_bucket, plot_success_vs_tokens

        files["success_by_bucket"] = plot_success_by_bucket(result.summary, out / "success_by_bucket.png")
        files["success_vs_tokens"] = plot_success_vs_tokens(result.summary, out / "success_vs_tokens.png")
    return files

"""sct_data: problem samplers for any domain and the training-dataset builder (docs/data.md).

The training mix (the paper's by default), random-walk problems for any domain with lengths
certified by A*, and a builder that writes Hugging Face chat datasets (JSONL and Parquet) in
parallel, resuming after a crash with the same result.  Names load on first use, so loading
the plugin stays cheap.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "BuildConfig": "config", "BuildResult": "builder", "DatasetBuilder": "builder", "MESSAGE_KEYS": "output",
    "Mix": "mix", "MixEntry": "mix", "PAPER_MIX": "mix", "RandomWalkFamily": "walk", "RandomWalkSampler": "walk",
    "WalkSource": "mix", "cot_names": "units", "domain_text_of": "domain_mix", "held_out_for": "mix",
    "load_dataset": "output", "problem_key": "problems", "single_domain_mix": "domain_mix",
}

__all__ = [
    "MESSAGE_KEYS", "PAPER_MIX", "BuildConfig", "BuildResult", "DatasetBuilder", "Mix", "MixEntry", "RandomWalkFamily",
    "RandomWalkSampler", "WalkSource", "build_dataset", "cot_names", "domain_text_of", "held_out_for", "load_dataset",
    "problem_key", "single_domain_mix",
]

if TYPE_CHECKING:
    from sct_sdk import Sct

    from .builder import BuildResult, DatasetBuilder
    from .config import BuildConfig
    from .domain_mix import domain_text_of, single_domain_mix
    from .mix import PAPER_MIX, Mix, MixEntry, WalkSource, held_out_for
    from .output import MESSAGE_KEYS, load_dataset
    from .problems import problem_key
    from .units import cot_names
    from .walk import RandomWalkFamily, RandomWalkSampler


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'sct_data' has no attribute '{name}'")


def build_dataset(sct: "Sct", out, config: "BuildConfig | None" = None, *, workers: int | None = 1,
                  executor: str = "process") -> "BuildResult":
    """Build ``config`` (default: the paper's mix with symbolic CoT) into folder ``out`` with the
    plugins of ``sct``, reporting progress as its events, on ``workers`` worker processes (or Ray
    tasks with ``executor="ray"``).  Forked worker processes share ``sct``; Ray tasks (and
    processes started afresh where ``fork`` is missing) load the installed plugins and
    ``config.plugins``."""
    from .builder import DatasetBuilder
    from .config import BuildConfig
    from .executors import make_executor

    runner = make_executor(executor, workers)
    try:
        return DatasetBuilder(sct, config or BuildConfig(), out, runner).build()
    finally:
        runner.shutdown()

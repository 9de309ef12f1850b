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
    "BuildConfig": "config", "BuildResult": "builder", "DatasetBuilder": "builder", "Mix": "mix",
    "MixEntry": "mix", "PAPER_MIX": "mix", "RandomWalkFamily": "walk", "RandomWalkSampler": "walk",
    "WalkSource": "mix", "load_dataset": "output", "problem_key": "problems",
}

__all__ = [
    "PAPER_MIX", "BuildConfig", "BuildResult", "DatasetBuilder", "Mix", "MixEntry", "RandomWalkFamily",
    "RandomWalkSampler", "WalkSource", "build_dataset", "load_dataset", "problem_key",
]

if TYPE_CHECKING:
    from .builder import BuildResult, DatasetBuilder
    from .config import BuildConfig
    from .mix import PAPER_MIX, Mix, MixEntry, WalkSource
    from .output import load_dataset
    from .problems import problem_key
    from .walk import RandomWalkFamily, RandomWalkSampler


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'sct_data' has no attribute '{name}'")


def build_dataset(out, config: BuildConfig | None = None, workers: int | None = 1, executor: str = "process",
                  progress=None) -> BuildResult:
    """Build ``config`` (default: the paper's mix with symbolic CoT) into folder ``out`` with
    ``workers`` worker processes (or Ray tasks with ``executor="ray"``)."""
    from .builder import DatasetBuilder
    from .config import BuildConfig
    from .executors import make_executor

    runner = make_executor(executor, workers)
    try:
        return DatasetBuilder(config or BuildConfig(), out, runner, progress).build()
    finally:
        runner.shutdown()

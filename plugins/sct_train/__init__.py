"""sct_train: SFT, constrained RL and DPO with trl on rewards from the domain; the paper's recipes.

``train_sft``, ``train_rl`` and ``train_dpo`` take a settings dataclass (``SFTSettings``,
``RLSettings``, ``DPOSettings``; the paper's defaults) and write ``output_dir/final`` (a
Hugging Face model directory) and ``output_dir/train.json``; a killed run resumes from its
last checkpoint.  The plugin registers them as the trainers ``sft``, ``rl`` and ``dpo``
(``TRAINERS``).  ``load_rows`` reads the rows of a dataset; ``quiet_libraries`` silences
datasets' and transformers' own progress bars.  torch, transformers and trl load on first
use.  See docs/training.md.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_EXPORTS = {
    "train_sft": "sft", "train_rl": "rl", "train_dpo": "dpo", "SFTSettings": "settings", "RLSettings": "settings",
    "DPOSettings": "settings", "LoraSettings": "settings", "SamplingSettings": "settings", "DualAscent": "dual",
    "PAPER_RECIPES": "recipes", "TRAINERS": "trainers", "load_rows": "rows", "quiet_libraries": "runtime",
    "parse_overrides": "cli",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'sct_train' has no attribute '{name}'")

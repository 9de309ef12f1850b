"""Supervised fine-tuning with trl's SFTTrainer: loss on the assistant turn only."""

from __future__ import annotations

from typing import Any

from .rows import load_rows, rows_prompt_style, sft_dataset
from .runtime import (
    Progress, common_args, finished, load_tokenizer, peft_config, progress_callbacks, run_trainer,
)
from .settings import SFTSettings


def train_sft(settings: SFTSettings, progress: Progress | None = None) -> dict[str, Any]:
    """Fine-tune ``settings.model`` on the assistant turns of ``settings.data``.

    Resumes from the newest checkpoint in ``output_dir``; returns the summary written to
    ``output_dir/train.json`` (the model is in ``output_dir/final``).  A finished run is not
    repeated.
    """
    done = finished(settings.output_dir)
    if done is not None:
        return done
    trainer, rows = sft_trainer(settings, progress)
    return run_trainer(trainer, settings, "sft",
                       {"rows": len(rows), "prompt_style": rows_prompt_style(rows, settings.model)})


def sft_trainer(settings: SFTSettings, progress: Progress | None = None) -> tuple[Any, list[dict[str, Any]]]:
    """trl's ``SFTTrainer`` for ``settings`` (prompt/completion rows: loss on the completion) and the rows."""
    from trl import SFTConfig, SFTTrainer

    rows = load_rows(settings.data, settings.split, settings.limit)
    args = SFTConfig(**common_args(settings), max_length=settings.max_length, completion_only_loss=True,
                     train_sampling_strategy="group_by_length" if settings.group_by_length else "random")
    trainer = SFTTrainer(model=settings.model, args=args, train_dataset=sft_dataset(rows),
                         processing_class=load_tokenizer(settings.model), peft_config=peft_config(settings),
                         callbacks=progress_callbacks(progress))
    return trainer, rows

"""Supervised fine-tuning with trl's SFTTrainer: loss on the assistant turn only."""

from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, Callable

from .rows import load_rows, sft_dataset
from .runtime import FINAL, common_args, finished, last_checkpoint, load_tokenizer, peft_config, save_final, throughput
from .settings import SFTSettings

#: ``progress(step, total_steps, logs)`` after each logging step
Progress = Callable[[int, int, dict[str, Any]], None]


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
    return run_trainer(trainer, settings, "sft", {"rows": len(rows)})


def sft_trainer(settings: SFTSettings, progress: Progress | None = None) -> tuple[Any, list[dict[str, Any]]]:
    """trl's ``SFTTrainer`` for ``settings`` (prompt/completion rows: loss on the completion) and the rows."""
    from trl import SFTConfig, SFTTrainer

    rows = load_rows(settings.data, settings.split, settings.limit)
    args = SFTConfig(**common_args(settings), max_length=settings.max_length, completion_only_loss=True)
    trainer = SFTTrainer(model=settings.model, args=args, train_dataset=sft_dataset(rows),
                         processing_class=load_tokenizer(settings.model), peft_config=peft_config(settings),
                         callbacks=progress_callbacks(progress))
    return trainer, rows


def run_trainer(trainer: Any, settings: Any, kind: str, extra: dict[str, Any]) -> dict[str, Any]:
    """Train (from the last checkpoint, if any), save ``final/`` and the summary; return it."""
    from transformers.trainer_callback import PrinterCallback

    trainer.remove_callback(PrinterCallback)  # logs go to train.json and the caller's progress
    checkpoint = last_checkpoint(settings.output_dir)
    start_step = int(checkpoint.name.split("-")[1]) if checkpoint else 0
    started = time.perf_counter()
    output = trainer.train(resume_from_checkpoint=str(checkpoint) if checkpoint else None)
    runtime = time.perf_counter() - started
    history = trainer.state.log_history
    summary = {
        "kind": kind,
        "settings": asdict(settings),
        "resumed_from": checkpoint.name if checkpoint else None,
        "global_step": trainer.state.global_step,
        "train_loss": output.training_loss,
        "throughput": throughput(history, runtime, start_step),
        "log": history,
        "model": str(Path(settings.output_dir) / FINAL),
        **extra,
    }
    save_final(trainer, settings.output_dir, summary)
    return summary


def progress_callbacks(progress: Progress | None) -> list:
    if progress is None:
        return []
    from transformers import TrainerCallback

    class _Progress(TrainerCallback):
        def on_log(self, args, state, control, logs=None, **kwargs):
            progress(state.global_step, state.max_steps, dict(logs or {}))

    return [_Progress()]

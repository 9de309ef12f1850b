"""Where and how a trainer runs: device and precision, LoRA, checkpoints, the saved model."""

from __future__ import annotations

import json
import os
import re
import shutil
import time
from dataclasses import asdict
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.files import write_json_atomic
from sct_sdk.trainers import TrainResult

from .settings import TrainSettings

#: the trained model directory inside ``output_dir`` (a normal Hugging Face model folder)
FINAL = "final"
#: what a finished stage wrote besides the model (metrics, throughput, settings)
SUMMARY = "train.json"

if TYPE_CHECKING:
    from sct_sdk.progress import ProgressTask


def quiet_libraries() -> None:
    """No per-example progress bars or advisory warnings from datasets / transformers: sct
    shows its own progress, and the logs go to ``train.json``."""
    import datasets
    from transformers.utils import logging

    datasets.disable_progress_bars()
    logging.set_verbosity_error()
    logging.disable_progress_bar()


def precision_args(precision: str) -> dict[str, Any]:
    """``TrainingArguments`` fields for ``precision`` on the devices there are."""
    import torch

    cuda = torch.cuda.is_available()
    if precision == "auto":
        precision = "bf16" if cuda and torch.cuda.is_bf16_supported() else "fp32"
    if precision in ("bf16", "fp16") and not cuda:
        raise SctError(f"precision '{precision}' needs a GPU; use 'auto' or 'fp32' on CPU")
    return {"use_cpu": not cuda, "bf16": precision == "bf16", "fp16": precision == "fp16"}


def common_args(settings: TrainSettings) -> dict[str, Any]:
    """The ``TrainingArguments`` every trainer shares."""
    quiet_libraries()
    return {
        "output_dir": settings.output_dir,
        "num_train_epochs": settings.epochs,
        "max_steps": settings.max_steps,
        "learning_rate": settings.learning_rate,
        "per_device_train_batch_size": settings.per_device_batch_size,
        "gradient_accumulation_steps": settings.gradient_accumulation_steps,
        "lr_scheduler_type": settings.lr_scheduler,
        "warmup_steps": settings.warmup_ratio,  # a float in [0, 1): a share of the steps
        "weight_decay": settings.weight_decay,
        "max_grad_norm": settings.max_grad_norm,
        "optim": "adamw_torch",
        "activation_checkpointing": settings.gradient_checkpointing,
        "seed": settings.seed,
        "data_seed": settings.seed,
        "save_strategy": "steps",
        "save_steps": settings.save_steps,
        "save_total_limit": settings.save_total_limit,
        "logging_steps": settings.logging_steps,
        "report_to": [],
        "disable_tqdm": True,
        "dataloader_num_workers": 0,
        **precision_args(settings.precision),
    }


def peft_config(settings: TrainSettings):
    """peft's ``LoraConfig`` when the settings ask for LoRA, else ``None``."""
    if settings.lora is None:
        return None
    try:
        from peft import LoraConfig
    except ImportError:
        raise SctError("LoRA needs peft: pip install 'sct[train]'") from None
    lora = settings.lora
    return LoraConfig(r=lora.r, lora_alpha=lora.alpha, lora_dropout=lora.dropout,
                      target_modules=lora.target_modules, task_type="CAUSAL_LM")


def last_checkpoint(output_dir: str | Path) -> Path | None:
    """The newest complete ``checkpoint-N`` (its trainer state written), or ``None``."""
    found = []
    for path in Path(output_dir).glob("checkpoint-*"):
        match = re.fullmatch(r"checkpoint-(\d+)", path.name)
        if match and (path / "trainer_state.json").is_file():
            found.append((int(match.group(1)), path))
    return max(found)[1] if found else None


def finished(output_dir: str | Path) -> TrainResult | None:
    """The result of a stage that finished in ``output_dir``, else ``None``."""
    summary = Path(output_dir) / SUMMARY
    if summary.is_file() and (Path(output_dir) / FINAL / "config.json").is_file():
        return TrainResult.from_json(json.loads(summary.read_text(encoding="utf-8")))
    return None


def save_final(trainer: Any, output_dir: str | Path, result: TrainResult) -> Path:
    """Write the trained model (LoRA merged), its tokenizer and the prompt style it learned
    (``result.prompt_style``, when known) to ``output_dir/final``, then the summary: a kill
    leaves either no ``train.json`` or a complete model."""
    from sct_sdk.prompts import record_prompt_style

    out = Path(output_dir)
    final, staging = out / FINAL, out / (FINAL + ".tmp")
    shutil.rmtree(staging, ignore_errors=True)
    model = trainer.model
    if hasattr(model, "merge_and_unload"):  # a peft model: save the adapter too, then merge it
        model.save_pretrained(out / "adapter")
        model = model.merge_and_unload()
    model.save_pretrained(staging)
    trainer.processing_class.save_pretrained(staging)
    if result.prompt_style:
        record_prompt_style(staging, result.prompt_style)
    shutil.rmtree(final, ignore_errors=True)
    os.replace(staging, final)
    write_json_atomic(out / SUMMARY, result.to_json())
    return final


def throughput(log_history: list[dict[str, Any]], runtime: float, start_step: int = 0) -> dict[str, Any]:
    """Tokens (trl's ``num_tokens``: prompt and completion) and optimizer steps per second of
    this process's part of a run (after ``start_step``, where it resumed)."""
    def last(key: str, up_to: float) -> float:
        return max((e.get(key, 0) for e in log_history if e.get("step", 0) <= up_to), default=0)

    tokens = last("num_tokens", float("inf")) - last("num_tokens", start_step)
    steps = last("step", float("inf")) - start_step
    return {"tokens": int(tokens), "steps": int(steps), "seconds": runtime,
            "tokens_per_second": tokens / runtime if runtime > 0 else None,
            "steps_per_second": steps / runtime if runtime > 0 else None}


def load_tokenizer(model: str):
    from transformers import AutoTokenizer

    try:
        tokenizer = AutoTokenizer.from_pretrained(model)
    except (OSError, ValueError) as exc:
        raise SctError(f"model '{model}': cannot load its tokenizer: {str(exc).splitlines()[0]}") from None
    if tokenizer.chat_template is None:
        raise SctError(f"model '{model}': the tokenizer has no chat template")
    if tokenizer.pad_token is None:
        tokenizer.pad_token = tokenizer.eos_token
    return tokenizer


def run_trainer(trainer: Any, settings: Any, kind: str, prompt_style: str | None, extra: dict[str, Any],
                dual_log: str | None = None) -> TrainResult:
    """Train (from the last checkpoint, if any), save ``final/`` (recording ``prompt_style``)
    and the summary; return the result."""
    from transformers.trainer_callback import PrinterCallback

    trainer.remove_callback(PrinterCallback)  # logs go to train.json and the caller's progress
    checkpoint = last_checkpoint(settings.output_dir)
    start_step = int(checkpoint.name.split("-")[1]) if checkpoint else 0
    started = time.perf_counter()
    output = trainer.train(resume_from_checkpoint=str(checkpoint) if checkpoint else None)
    runtime = time.perf_counter() - started
    history = trainer.state.log_history
    result = TrainResult(kind=kind, model=str(Path(settings.output_dir) / FINAL), global_step=trainer.state.global_step,
                         train_loss=output.training_loss, throughput=throughput(history, runtime, start_step),
                         log=history, resumed_from=checkpoint.name if checkpoint else None,
                         settings=asdict(settings), prompt_style=prompt_style, dual_log=dual_log, extra=extra)
    save_final(trainer, settings.output_dir, result)
    return result


def progress_info(logs: dict[str, Any]) -> str:
    """A short line for a progress bar from one trainer log entry."""
    return "  ".join(f"{k} {logs[k]:.3g}" for k in ("loss", "reward", "cpo/multiplier")
                     if isinstance(logs.get(k), (int, float)))


def progress_callbacks(progress: "ProgressTask | None") -> list:
    """A ``TrainerCallback`` updating ``progress`` after each logging step (step, total steps,
    the loss, reward and multiplier as its info)."""
    if progress is None:
        return []
    from transformers import TrainerCallback

    class _Progress(TrainerCallback):
        def on_log(self, args, state, control, logs=None, **kwargs):
            progress.update(state.global_step, state.max_steps, info=progress_info(dict(logs or {})))

    return [_Progress()]

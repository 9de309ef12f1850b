"""sct's SFT step against a bare PyTorch loop on the very same batches, measured in one run.

sct's trainer (``sct_train.sft``: trl's SFTTrainer, completion-only loss, length-grouped
batches) runs ``--steps`` optimizer steps on a `sct run` folder's data and base model while
every batch it collates is recorded; then a plain loop (forward with labels, backward, gradient
clipping, AdamW) replays those batches on a fresh copy of the same base model.  Both are
timed from the end of step ``--warmup`` to the end of the last step (the trainer's time
includes its data loading, logging and callbacks; the plain loop's batches are ready-made).
The pair runs ``--rounds`` times (these machines are noisy); the ratio printed is the median
of the rounds' ratios.

    .venv/bin/sct run --out runs/default          # once: data and base model
    .venv/bin/python benchmarks/sft_step.py runs/default [--steps 80] [--warmup 10] [--batch 8] [--rounds 3]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from harness import console, print_table


class RecordingCollator:
    """Wraps the trainer's collator and keeps a copy of every batch it builds."""

    def __init__(self, collate):
        self.collate, self.batches = collate, []

    def __call__(self, examples):
        batch = self.collate(examples)
        self.batches.append({k: v.clone() for k, v in batch.items() if hasattr(v, "clone")})
        return batch


def sct_steps(run: Path, out: Path, steps: int, batch: int, lr: float) -> tuple[list[float], list[dict]]:
    """End-of-step timestamps of sct's SFT trainer, and the batches it trained on."""
    from transformers import TrainerCallback

    from sct_train.settings import SFTSettings
    from sct_train.sft import sft_trainer

    settings = SFTSettings(model=str(run / "models" / "base"), data=str(run / "data"), output_dir=str(out),
                           max_steps=steps, per_device_batch_size=batch, gradient_accumulation_steps=1,
                           learning_rate=lr, save_steps=10 * steps, logging_steps=25, group_by_length=True)
    trainer, _ = sft_trainer(settings)
    recorder = RecordingCollator(trainer.data_collator)
    trainer.data_collator = recorder
    stamps: list[float] = []

    class Stamp(TrainerCallback):
        def on_step_end(self, args, state, control, **kwargs):
            stamps.append(time.perf_counter())

    trainer.add_callback(Stamp())
    trainer.train()
    return stamps, recorder.batches[:steps]


def plain_steps(model_dir: Path, batches: list[dict], lr: float) -> list[float]:
    """End-of-step timestamps of a bare PyTorch loop replaying ``batches``."""
    import torch
    from transformers import AutoModelForCausalLM

    model = AutoModelForCausalLM.from_pretrained(model_dir)
    model.train()
    optimizer = torch.optim.AdamW(model.parameters(), lr=lr, weight_decay=0.0)
    stamps = []
    for batch in batches:
        loss = model(input_ids=batch["input_ids"], attention_mask=batch.get("attention_mask"),
                     labels=batch["labels"]).loss
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        optimizer.step()
        optimizer.zero_grad()
        stamps.append(time.perf_counter())
    return stamps


def per_step(stamps: list[float], warmup: int) -> float:
    return (stamps[-1] - stamps[warmup - 1]) / (len(stamps) - warmup)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path, help="a `sct run` output folder (its data/ and models/base)")
    parser.add_argument("--steps", type=int, default=80)
    parser.add_argument("--warmup", type=int, default=10)
    parser.add_argument("--batch", type=int, default=8)
    parser.add_argument("--lr", type=float, default=5e-4)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    rows, ratios = [], []
    for round_ in range(1, args.rounds + 1):
        with tempfile.TemporaryDirectory() as tmp:
            sct_stamps, batches = sct_steps(args.run, Path(tmp) / "sft", args.steps, args.batch, args.lr)
        plain = per_step(plain_steps(args.run / "models" / "base", batches, args.lr), args.warmup)
        ours = per_step(sct_stamps, args.warmup)
        tokens = sum(int(b["attention_mask"].sum()) for b in batches[args.warmup:]) / (len(batches) - args.warmup)
        ratios.append(plain / ours)
        rows.append([str(round_), f"{plain:.3f}", f"{ours:.3f}", f"{tokens / plain:.0f}", f"{tokens / ours:.0f}",
                     f"{plain / ours:.2f}"])
    print_table(f"SFT step, batch {args.batch}, {args.steps - args.warmup} timed steps per loop and round",
                ["round", "plain s/step", "sct s/step", "plain tokens/s", "sct tokens/s", "sct speed / plain"], rows)
    console.print(f"sct / plain = {statistics.median(ratios):.2f} (median of {args.rounds} rounds)")


if __name__ == "__main__":
    main()

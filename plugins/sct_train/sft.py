"""Supervised fine-tuning with trl's SFTTrainer: loss on the assistant turns only (in a tool
conversation, its tool calls and final answer, not the tool results)."""

from __future__ import annotations

import random
from typing import TYPE_CHECKING, Any, Iterator

from sct_sdk.errors import SctError
from sct_sdk.trainers import TrainResult

from .rows import rows_prompt_style, settings_rows, sft_dataset, uses_tools
from .runtime import common_args, finished, load_tokenizer, peft_config, progress_callbacks, run_trainer
from .settings import SFTSettings

if TYPE_CHECKING:
    from sct_sdk.progress import ProgressTask


def train_sft(settings: SFTSettings, progress: "ProgressTask | None" = None) -> TrainResult:
    """Fine-tune ``settings.model`` on the assistant turns of ``settings.data``, reporting the
    steps on ``progress``.

    Resumes from the newest checkpoint in ``output_dir``; returns the result also written to
    ``output_dir/train.json`` (the model is in ``output_dir/final``).  A finished run is not
    repeated.
    """
    done = finished(settings.output_dir)
    if done is not None:
        return done
    trainer, rows = sft_trainer(settings, progress)
    return run_trainer(trainer, settings, "sft", rows_prompt_style(rows, settings.model), {"rows": len(rows)})


class LengthGroupedBatches:
    """A sampler of examples in batches of similar length, the batches in random order.

    Each epoch the examples are shuffled, cut into chunks of ``chunk`` batches, sorted by length
    within a chunk and cut into batches; then the batches are shuffled.  (transformers'
    ``LengthGroupedSampler`` leaves each chunk's batches in descending length order, so training
    sweeps from long to short problems every 50 steps; on plan data that costs a quarter of the
    held-out success, docs/benchmarks.md.)  The order depends only on ``seed`` and the epoch,
    so a resumed run sees the batches it would have seen.
    """

    def __init__(self, lengths: list[int], batch_size: int, seed: int, chunk: int = 50):
        self.lengths, self.batch_size, self.seed, self.chunk = lengths, batch_size, seed, chunk
        self.epoch = 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = epoch

    def __len__(self) -> int:
        return len(self.lengths)

    def __iter__(self) -> Iterator[int]:
        rng = random.Random(f"{self.seed}:{self.epoch}")
        order = rng.sample(range(len(self.lengths)), len(self.lengths))
        span = self.batch_size * self.chunk
        batches = []
        for start in range(0, len(order), span):
            part = sorted(order[start:start + span], key=self.lengths.__getitem__)
            batches += [part[i:i + self.batch_size] for i in range(0, len(part), self.batch_size)]
        rng.shuffle(batches)
        batches.sort(key=lambda batch: len(batch) < self.batch_size)  # a short batch last: the loader
        return iter([i for batch in batches for i in batch])  # cuts this order every batch_size indices


def sft_trainer(settings: SFTSettings, progress: "ProgressTask | None" = None) -> tuple[Any, list[dict[str, Any]]]:
    """trl's ``SFTTrainer`` for ``settings`` (prompt/completion rows: loss on the completion) and the rows."""
    from trl import SFTConfig, SFTTrainer

    class Trainer(SFTTrainer):
        def _get_train_sampler(self, train_dataset=None):
            if not settings.group_by_length:
                return super()._get_train_sampler(train_dataset)
            dataset = train_dataset if train_dataset is not None else self.train_dataset
            return LengthGroupedBatches([len(ids) for ids in dataset["input_ids"]],
                                        self.args.train_batch_size * self.args.gradient_accumulation_steps,
                                        settings.seed)

    rows = settings_rows(settings)
    tokenizer = load_tokenizer(settings.model)
    tools = uses_tools(rows)
    if tools and "{% generation %}" not in (tokenizer.chat_template or ""):
        raise SctError(f"{settings.data}: the rows are tool conversations, and the chat template of {settings.model} "
                       "marks no assistant turns ({% generation %}), so the loss would fall on the tool results too; "
                       "use a model whose template marks them (every model sct builds does)")
    args = SFTConfig(**common_args(settings), max_length=settings.max_length, completion_only_loss=True,
                     assistant_only_loss=tools)
    trainer = Trainer(model=settings.model, args=args, train_dataset=sft_dataset(rows), processing_class=tokenizer,
                      peft_config=peft_config(settings), callbacks=progress_callbacks(progress))
    return trainer, rows

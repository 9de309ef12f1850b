"""What ``sct train sft|rl|dpo`` is asked to do: one frozen dataclass per trainer.

Defaults are the paper's (App. "Training Implementation Details"): SFT 5 epochs, lr 1e-5,
per-device batch 2, gradient accumulation 2, Adam; RL (CPO) lr 1e-6, KL beta 0.1, cost
limit d 0.25, constraint weight lambda 0.5, 3 epochs, effective batch 4, gradient clipping
1.0, sampling temperature 0.6, top-p 0.95, up to 16,384 new tokens.  Config files hold the
same fields (``configs/*.toml``); ``sct_sdk.configs`` checks each one.
"""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.configs import choice
from sct_sdk.errors import ConfigError

PRECISIONS = ("auto", "fp32", "bf16", "fp16")
SCHEDULERS = ("linear", "cosine", "constant", "constant_with_warmup")


def _positive(obj: object, *names: str) -> None:
    for name in names:
        value = getattr(obj, name)
        if value < 1:
            raise ConfigError(name, f"must be at least 1, got {value}")


@dataclass(frozen=True)
class LoraSettings:
    """LoRA adapters through peft instead of full fine-tuning (merged into the saved model)."""

    r: int = 16
    alpha: int = 32
    dropout: float = 0.05
    target_modules: str = "all-linear"

    def __post_init__(self) -> None:
        _positive(self, "r", "alpha")
        if not 0 <= self.dropout < 1:
            raise ConfigError("dropout", f"{self.dropout} is not in [0, 1)")


@dataclass(frozen=True)
class TrainSettings:
    """Fields every trainer shares.

    ``model``: a Hugging Face causal-LM directory (or hub id, when the hub is reachable);
    ``data``: a folder written by ``sct data build`` (its ``split``), or a ``.jsonl`` /
    ``.parquet`` file of its rows; ``output_dir``: checkpoints, logs and ``final/`` (the
    trained model directory).  ``max_steps`` > 0 overrides ``epochs``.  ``precision="auto"``:
    bf16 on a GPU that supports it, fp32 on CPU.  ``offset``, ``limit``: use the rows from
    row ``offset`` on (0-based), at most ``limit`` of them (e.g. SFT on the first 6,000 rows,
    RL on the prompts after them, which SFT never saw).
    """

    model: str
    data: str
    output_dir: str
    split: str = "train"
    limit: int | None = None
    offset: int = 0
    epochs: float = 5.0
    max_steps: int = -1
    learning_rate: float = 1e-5
    per_device_batch_size: int = 2
    gradient_accumulation_steps: int = 2
    lr_scheduler: str = choice("linear", *SCHEDULERS)
    warmup_ratio: float = 0.0
    weight_decay: float = 0.0
    max_grad_norm: float = 1.0
    precision: str = choice("auto", *PRECISIONS)
    gradient_checkpointing: bool = False
    lora: LoraSettings | None = None
    seed: int = 0
    save_steps: int = 100
    save_total_limit: int = 2
    logging_steps: int = 10

    def __post_init__(self) -> None:
        _positive(self, "per_device_batch_size", "gradient_accumulation_steps", "save_steps", "save_total_limit",
                  "logging_steps")
        if self.epochs <= 0 and self.max_steps <= 0:
            raise ConfigError("epochs", "give epochs > 0 or max_steps > 0")
        if self.learning_rate <= 0:
            raise ConfigError("learning_rate", f"must be > 0, got {self.learning_rate}")
        if self.limit is not None and self.limit < 1:
            raise ConfigError("limit", f"must be at least 1, got {self.limit}")
        if self.offset < 0:
            raise ConfigError("offset", f"must be >= 0, got {self.offset}")
        if not 0 <= self.warmup_ratio < 1:
            raise ConfigError("warmup_ratio", f"{self.warmup_ratio} is not in [0, 1)")


@dataclass(frozen=True)
class SFTSettings(TrainSettings):
    """Supervised fine-tuning on the assistant turns (loss on the completion only).

    ``max_length``: truncate longer examples (``None``: keep every token).
    ``group_by_length``: batches of examples of similar length (less padding, the same
    examples per epoch), in random order, instead of uniformly shuffled examples
    (``sct_train.sft.LengthGroupedBatches``).
    """

    max_length: int | None = None
    group_by_length: bool = False


@dataclass(frozen=True)
class SamplingSettings:
    """How training samples completions (RL rollouts, DPO candidates): the paper's values."""

    temperature: float = 0.6
    top_p: float = 0.95
    max_new_tokens: int = 16384

    def __post_init__(self) -> None:
        if self.temperature <= 0:
            raise ConfigError("temperature", f"must be > 0 to sample, got {self.temperature}")
        if not 0 < self.top_p <= 1:
            raise ConfigError("top_p", f"{self.top_p} is not in (0, 1]")
        _positive(self, "max_new_tokens")


@dataclass(frozen=True)
class RLSettings(TrainSettings):
    """Online RL on trl's GRPOTrainer with rewards from the domain.

    ``objective``: ``cpo`` maximises the goal-fraction reward R subject to the expected
    constraint cost C <= ``cost_limit`` (d) by a Lagrange multiplier updated by dual ascent
    (``multiplier_init``, ``multiplier_lr``), with a KL penalty ``beta`` to the reference
    model; any other objective ``X`` maximises the registered reward function ``X_reward``
    alone (``lccs``: SCT_LCCS; ``success``: the 0/1 success reward; ``sct_train.rl.objectives``).
    ``cost_weight`` is C's lambda (invalid-state weight).  ``num_generations``: completions
    per prompt (GRPO's group).
    """

    objective: str = "cpo"
    epochs: float = 3.0
    learning_rate: float = 1e-6
    per_device_batch_size: int = 2
    gradient_accumulation_steps: int = 2
    num_generations: int = 4
    beta: float = 0.1
    cost_limit: float = 0.25
    cost_weight: float = 0.5
    multiplier_init: float = 1.0
    multiplier_lr: float = 0.05
    sampling: SamplingSettings = SamplingSettings()
    logging_steps: int = 1

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.num_generations < 2:
            raise ConfigError("num_generations", f"GRPO needs at least 2 completions per prompt, got {self.num_generations}")
        batch = self.per_device_batch_size * self.gradient_accumulation_steps
        if batch % self.num_generations:
            raise ConfigError("num_generations", f"{self.num_generations} does not divide the batch of "
                                                 f"per_device_batch_size x gradient_accumulation_steps = {batch}")
        for name in ("beta", "cost_limit", "cost_weight", "multiplier_init", "multiplier_lr"):
            if getattr(self, name) < 0:
                raise ConfigError(name, f"must be >= 0, got {getattr(self, name)}")


@dataclass(frozen=True)
class DPOSettings(TrainSettings):
    """DPO (trl's DPOTrainer) on pairs of a validated and a failed completion per prompt.

    ``samples_per_prompt`` completions are drawn from ``model`` for every prompt and
    validated; a prompt whose samples all fail takes the dataset's reference answer (a
    certified plan) as the chosen one; a prompt whose samples all succeed gives no pair.
    """

    epochs: float = 3.0
    learning_rate: float = 1e-6
    beta: float = 0.1
    samples_per_prompt: int = 4
    sampling: SamplingSettings = SamplingSettings()
    max_length: int | None = None

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.samples_per_prompt < 1:
            raise ConfigError("samples_per_prompt", f"must be at least 1, got {self.samples_per_prompt}")
        if self.beta <= 0:
            raise ConfigError("beta", f"must be > 0, got {self.beta}")


"""The trainers sct_train registers: ``sft``, ``rl`` and ``dpo`` (``sct_sdk.trainers.Trainer``)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .settings import DPOSettings, RLSettings, SFTSettings

if TYPE_CHECKING:
    from sct_sdk import Sct
    from sct_sdk.progress import ProgressTask
    from sct_sdk.trainers import TrainResult


class SFT:
    """Supervised fine-tuning on the assistant turns (``sct_train.sft.train_sft``)."""

    kind = "sft"
    settings_type = SFTSettings

    def objectives(self, sct: "Sct") -> tuple[str, ...]:
        return ()

    def train(self, settings: SFTSettings, sct: "Sct", progress: "ProgressTask") -> "TrainResult":
        from .sft import train_sft

        return train_sft(settings, progress)


class RL:
    """Online RL with GRPO on the registered reward functions (``sct_train.rl.train_rl``)."""

    kind = "rl"
    settings_type = RLSettings

    def objectives(self, sct: "Sct") -> tuple[str, ...]:
        from .rl import objectives

        return objectives(sct)

    def train(self, settings: RLSettings, sct: "Sct", progress: "ProgressTask") -> "TrainResult":
        from .rl import train_rl

        return train_rl(settings, sct, progress)


class DPO:
    """DPO on pairs of validated and failed samples of the model (``sct_train.dpo.train_dpo``)."""

    kind = "dpo"
    settings_type = DPOSettings

    def objectives(self, sct: "Sct") -> tuple[str, ...]:
        return ()

    def train(self, settings: DPOSettings, sct: "Sct", progress: "ProgressTask") -> "TrainResult":
        from .dpo import train_dpo

        return train_dpo(settings, sct, progress)


TRAINERS = (SFT(), RL(), DPO())

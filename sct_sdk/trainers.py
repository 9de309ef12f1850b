"""Trainers: one plugin component per training-stage kind (``sft``, ``rl``, ``dpo``, ...).

A recipe's ``Stage(kind, objective)`` names a trainer by its ``kind``; ``sct run`` builds the
trainer's settings (``settings_type``) from the config table of that kind, sets the model, the
data and the output folder of each stage, and calls ``train``.  Plugins register trainers with
``sct_register_trainers``; ``sct.trainers.get(kind)`` finds one.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

from .errors import ConfigError

if TYPE_CHECKING:
    from .host import Sct
    from .progress import ProgressTask

#: the settings fields ``sct run`` sets for every stage (a trainer's ``settings_type`` has them)
PIPELINE_FIELDS = ("model", "data", "output_dir")

@dataclass(frozen=True)
class TrainResult:
    """What a training stage produced.

    ``model``: the trained model directory; ``log``: the trainer's log entries (one per logged
    step); ``throughput``: tokens and steps per second (``tokens``, ``steps``, ``seconds``,
    ``tokens_per_second``, ``steps_per_second``); ``resumed_from``: the checkpoint this
    process started from; ``prompt_style``: the prompt style the model learned (recorded in
    its directory; ``None``: not known); ``dual_log``: the CPO multiplier's log (``None`` for
    other objectives); ``extra``: the trainer's own figures (``rows``, ``pairs``, ``objective``, ...).
    """

    kind: str
    model: str
    global_step: int
    train_loss: float | None
    throughput: dict[str, Any]
    log: list[dict[str, Any]] = field(default_factory=list)
    resumed_from: str | None = None
    settings: dict[str, Any] = field(default_factory=dict)
    prompt_style: str | None = None
    dual_log: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        """The flat summary (``train.json``): the fields, ``extra``'s keys beside them."""
        out = {name: getattr(self, name) for name in _FIELDS}
        if self.dual_log is None:
            del out["dual_log"]
        return {**out, **self.extra}

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> "TrainResult":
        return cls(**{k: v for k, v in data.items() if k in _FIELDS},
                   extra={k: v for k, v in data.items() if k not in _FIELDS})


#: the keys of a ``train.json`` summary that are fields of ``TrainResult`` (the others: ``extra``)
_FIELDS = tuple(f.name for f in fields(TrainResult) if f.name != "extra")


@runtime_checkable
class Trainer(Protocol):
    """Runs one kind of training stage.

    ``settings_type`` is the frozen dataclass of its settings (with the fields
    ``PIPELINE_FIELDS``; a config table of the trainer's kind fills the others).
    ``objectives(sct)``: what a stage of this kind may optimise (``Stage("rl", "cpo")``); an
    empty tuple: stages of this kind take no objective.  A trainer with objectives has an
    ``objective`` settings field, which ``sct run`` sets from the stage.  ``train`` reports on
    ``progress`` (``progress.update(step, total, info=...)``) and resumes where a killed run
    stopped when it can.
    """

    kind: str
    settings_type: type

    def objectives(self, sct: "Sct") -> tuple[str, ...]: ...

    def train(self, settings: Any, sct: "Sct", progress: "ProgressTask") -> TrainResult: ...


def check_objective(trainer: Trainer, settings: Any, sct: "Sct", prefix: str = "") -> None:
    """A ``ConfigError`` on ``<prefix>objective`` when ``settings.objective`` is not one of
    the objectives ``trainer`` offers on ``sct`` (nothing to check for a trainer with none)."""
    allowed = trainer.objectives(sct)
    if allowed and settings.objective not in allowed:
        raise ConfigError(f"{prefix}objective",
                          f"'{settings.objective}' is not allowed (allowed: {', '.join(allowed)})")

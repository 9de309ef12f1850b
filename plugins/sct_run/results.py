"""What the stages of ``sct run`` hand one another, with the JSON form ``stages.jsonl`` keeps.

Each record's ``to_json`` is the ``result`` of its line in ``stages.jsonl`` (and its part of
``report.json``); ``from_json`` reads it back when a run resumes.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, TypeVar

from sct_sdk.trainers import TrainResult

R = TypeVar("R", bound="Record")


class Record:
    """``to_json``: the fields by name (``JSON_KEYS`` renames some; a field in ``OMIT_NONE``
    is left out while ``None``); ``from_json`` is its inverse."""

    JSON_KEYS: ClassVar[dict[str, str]] = {}
    OMIT_NONE: ClassVar[tuple[str, ...]] = ()

    def to_json(self) -> dict[str, Any]:
        out = {}
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if value is None and f.name in self.OMIT_NONE:
                continue
            out[self.JSON_KEYS.get(f.name, f.name)] = list(value) if isinstance(value, tuple) else value
        return out

    @classmethod
    def from_json(cls: type[R], data: dict[str, Any]) -> R:
        names = {cls.JSON_KEYS.get(f.name, f.name): f.name for f in fields(cls)}  # type: ignore[arg-type]
        return cls(**{names[key]: value for key, value in data.items()})


@dataclass(frozen=True)
class DomainResult(Record):
    """The run's domain: ``source`` ``built-in``, ``file`` or ``induced`` (by ``model``);
    ``generator``: a built-in generator draws its problems; ``seeds``: the problem files random
    walks start from (an induced domain's)."""

    name: str
    source: str
    file: str
    generator: bool
    seeds: tuple[str, ...] = ()
    model: str | None = None

    OMIT_NONE: ClassVar[tuple[str, ...]] = ("model",)

    def __post_init__(self) -> None:
        object.__setattr__(self, "seeds", tuple(self.seeds))


@dataclass(frozen=True)
class DataResult(Record):
    """One training set built (``sct data build``): its folder, CoT writer, prompt style and
    split sizes."""

    folder: str
    cot: str
    prompt_style: str
    train: int
    held_out: int


@dataclass(frozen=True)
class BaseModel(Record):
    """The model training starts from: given (``built`` false) or built here (its parameter
    count and tokenizer kind)."""

    label: str
    model: str
    built: bool
    parameters: int | None = None
    tokenizer: str | None = None

    OMIT_NONE: ClassVar[tuple[str, ...]] = ("parameters", "tokenizer")


@dataclass(frozen=True)
class TrainedModel(Record):
    """A model after a training stage: its label, the stage (``sft``, ``rl-cpo``, ...), the label
    of the model it started ``from_``, and what the trainer reported."""

    label: str
    model: str
    stage: str
    from_: str
    output_dir: str
    global_step: int
    train_loss: float | None
    throughput: dict[str, Any]
    log: list[dict[str, Any]] = field(default_factory=list)
    dual_log: str | None = None

    JSON_KEYS: ClassVar[dict[str, str]] = {"from_": "from"}

    @property
    def kind(self) -> str:
        """The trainer's kind (``rl`` for ``rl-cpo``)."""
        return self.stage.partition("-")[0]

    @classmethod
    def of(cls, result: TrainResult, label: str, stage: str, start: str, output_dir: str) -> "TrainedModel":
        return cls(label=label, model=result.model, stage=stage, from_=start, output_dir=output_dir,
                   global_step=result.global_step, train_loss=result.train_loss, throughput=result.throughput,
                   log=result.log, dual_log=result.dual_log)


@dataclass(frozen=True)
class EvalResult(Record):
    """The evaluation (``sct eval``): its folder, its summary and files."""

    folder: str
    summary: dict[str, Any]
    files: dict[str, str]


Model = BaseModel | TrainedModel

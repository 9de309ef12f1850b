"""Training recipes: what data a row of the paper's tables is trained on, and which stages run.

A recipe is data, not code: a stage names a registered trainer (``sct_sdk.trainers``) by its
kind, ``sct run`` runs a whole recipe (data, training, evaluation).  Plugins add recipes with
``sct_register_recipes``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .errors import SctError

if TYPE_CHECKING:
    from .host import Sct
    from .trainers import Trainer

#: who writes the CoT of an ``llm`` recipe: the model being trained, or a larger teacher
COT_AUTHORS = ("base", "teacher")


@dataclass(frozen=True)
class Stage:
    """One training stage: the ``kind`` of a registered trainer (``sft``, ``rl``, ``dpo``, ...)
    and, for a trainer that has objectives, the ``objective`` (``Stage("rl", "cpo")``)."""

    kind: str
    objective: str | None = None

    @property
    def label(self) -> str:
        return f"{self.kind}-{self.objective}" if self.objective else self.kind

    def trainer(self, sct: "Sct") -> "Trainer":
        """The trainer registered on ``sct`` for this stage's kind, its objective checked against
        the trainer's (an error lists the registered kinds, or the objectives there are)."""
        if self.kind not in sct.trainers:
            kinds = ", ".join(t.kind for t in sct.trainers) or "none registered"
            raise SctError(f"unknown stage kind '{self.kind}' (allowed: {kinds})")
        trainer = sct.trainers.get(self.kind)
        objectives = trainer.objectives(sct)
        if objectives and self.objective not in objectives:
            raise SctError(f"a stage of kind '{self.kind}' needs an objective out of {', '.join(objectives)}, "
                           f"not {self.objective!r}")
        if not objectives and self.objective is not None:
            raise SctError(f"a stage of kind '{self.kind}' takes no objective")
        return trainer

    @classmethod
    def of(cls, label: str) -> "Stage":
        """The stage a label names: ``"sft"``, ``"dpo"``, ``"rl-cpo"`` (``label``'s inverse)."""
        kind, _, objective = label.partition("-")
        return cls(kind, objective or None)


@dataclass(frozen=True)
class Recipe:
    """A row of the paper's tables.

    ``cot``: the CoT writer of the training data (``None``: no training data, an inference
    baseline); ``cot_author``: for ``cot="llm"``, whether the model itself (``base``) or the
    configured teacher writes it; ``stages``: training, in order, starting from the base
    model; ``method``: the inference method it is evaluated with (``sct_eval``).
    """

    name: str
    description: str
    cot: str | None = None
    stages: tuple[Stage, ...] = ()
    method: str = "direct"
    cot_author: str | None = None
    paper: str = ""

    def __post_init__(self) -> None:
        if self.stages and self.cot is None and any(s.kind == "sft" for s in self.stages):
            raise SctError(f"recipe '{self.name}': an sft stage needs training data (set cot)")
        if (self.cot == "llm") != (self.cot_author is not None):
            raise SctError(f"recipe '{self.name}': cot_author goes with cot='llm' only "
                           f"(allowed: {', '.join(COT_AUTHORS)})")
        if self.cot_author is not None and self.cot_author not in COT_AUTHORS:
            raise SctError(f"recipe '{self.name}': unknown cot_author '{self.cot_author}' "
                           f"(allowed: {', '.join(COT_AUTHORS)})")

    @property
    def trains(self) -> bool:
        return bool(self.stages)

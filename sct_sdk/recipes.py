"""Training recipes: what data a row of the paper's tables is trained on, and which stages run.

A recipe is data, not code: the ``sct_train`` plugin runs its stages, ``sct run`` runs a whole
recipe (data, training, evaluation).  Plugins add recipes with ``sct_register_recipes``.
"""

from __future__ import annotations

from dataclasses import dataclass

from .errors import SctError

#: what a training stage does
STAGE_KINDS = ("sft", "rl", "dpo")
#: what an RL stage optimises (reward functions of ``sct_rewards``)
RL_OBJECTIVES = ("cpo", "lccs", "success")
#: who writes the CoT of an ``llm`` recipe: the model being trained, or a larger teacher
COT_AUTHORS = ("base", "teacher")


@dataclass(frozen=True)
class Stage:
    """One training stage: ``sft``, ``rl`` (with an ``objective``) or ``dpo``."""

    kind: str
    objective: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in STAGE_KINDS:
            raise SctError(f"unknown stage kind '{self.kind}' (allowed: {', '.join(STAGE_KINDS)})")
        if self.kind == "rl" and self.objective not in RL_OBJECTIVES:
            raise SctError(f"an rl stage needs an objective out of {', '.join(RL_OBJECTIVES)}, not {self.objective!r}")
        if self.kind != "rl" and self.objective is not None:
            raise SctError(f"a {self.kind} stage takes no objective")

    @property
    def label(self) -> str:
        return f"rl-{self.objective}" if self.kind == "rl" else self.kind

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

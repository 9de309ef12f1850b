"""What a dataset build is asked to do, as one JSON-serialisable value.

Work units carry it to worker processes (local or Ray), and the output folder keeps it in
``data.json`` so that a resumed build can check it continues the same job.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from typing import Any

from sct_sdk.errors import SctError

from .mix import PAPER_MIX, Mix, MixEntry, WalkSource


@dataclass(frozen=True)
class BuildConfig:
    """A dataset build.

    ``cot``: the registered CoT writer for the assistant turn, ``"none"`` for plan-only targets
    (``<FINAL>plan</FINAL>``), or ``"tool-critique"`` for conversations that check a draft with
    the ``check_plan`` tool and then answer (``sct_data.critique``); the builder checks it
    against the CoT writers of its ``Sct`` (``sct_data.cot_names``).  ``suboptimal``: the
    fraction of problems (with optimal length below ``planner_max_length``) whose target plan is
    the ``planner``'s plan, with its search
    trace, instead of the certified optimal one; such plans may be longer than optimal.
    ``repeats``: training problems may repeat one another (small problem spaces, e.g. stacks of
    3-5 blocks, then keep their share of the mix); never a held-out problem or an evaluation task.
    ``rephrase``: put a paraphrase of the problem setting into the user prompt (the paper
    allows this in training).  ``prompt_style``: how the user turn puts the task
    (``sct_sdk.prompts.PROMPT_STYLES``: the paper's prompt, or ``compact`` for models built from
    scratch); rows record it.  ``plugins``: modules a worker that starts afresh (a Ray task, a
    spawned process) registers besides the installed plugins (e.g. a planner defined by a
    benchmark); the builder's process and the workers forked from it use the builder's ``Sct``.
    """

    mix: Mix = PAPER_MIX
    cot: str = "symbolic"
    model: str | None = None
    planner: str = "gbfs"
    suboptimal: float = 0.25
    planner_max_length: int = 20
    planner_timeout_s: float = 60.0
    rephrase: bool = False
    repeats: bool = False
    prompt_style: str = "paper"
    plugins: tuple[str, ...] = field(default=())

    def __post_init__(self) -> None:
        if self.cot == "llm" and not self.model:
            raise SctError("the 'llm' CoT writer needs a language model: give --model NAME")
        if not 0 <= self.suboptimal <= 1:
            raise SctError(f"suboptimal fraction {self.suboptimal} is not in [0, 1]")
        from sct_sdk.prompts import prompt_style

        prompt_style(self.prompt_style)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> BuildConfig:
        mix = dict(data["mix"])
        entries = []
        for e in mix["entries"]:
            e = dict(e)
            if e.get("walk"):
                w = dict(e["walk"])
                e["walk"] = WalkSource(**{**w, "problems_pddl": tuple(w["problems_pddl"])})
            e["weights"] = tuple(e["weights"])
            entries.append(MixEntry(**e))
        exclude = mix.get("exclude")
        mix = Mix(mix["name"], tuple(entries), mix["seed"],
                  None if exclude is None else tuple((s, int(k)) for s, k in exclude))
        return cls(**{**data, "mix": mix, "plugins": tuple(data.get("plugins", ()))})

    def fingerprint(self) -> str:
        return hashlib.sha256(json.dumps(self.to_json(), sort_keys=True).encode()).hexdigest()[:16]

"""What ``sct run`` does: one config (TOML or JSON), with an embedded default for 2 CPU cores.

The embedded default (``default.toml`` in this package; ``sct run --show-default`` prints it)
is the SCT recipe scaled to a CPU: built-in Blocksworld, training problems with 3-5 blocks from
the ``bw-small`` suite's families (stack, unstack, reorder; every optimal length such problems
have) with plan-only targets (``data.cot = "none"``: a model built from scratch cannot write
2,000-token CoT in minutes) in the ``compact`` prompt style (the states only), a 4-layer Llama
model (width 192) built from a word-level tokenizer trained on the data, SFT, then CPO,
evaluated greedily on 200 held-out problems and on ``bw-classic``.  Every section's fields are
checked when the file is read; names of registered components (CoT writers, suites, trainers)
are checked by the pipeline against its ``Sct``.  A table named after a registered trainer's kind (``[sft]``,
``[rl]``, ``[dpo]``, a plugin's) takes the fields of that trainer's settings (less ``model``,
``data`` and ``output_dir``, which the pipeline sets), starting from the trainer's defaults
(the paper's values); :func:`trainer_settings` checks them against the registered trainers.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sct_data import held_out_for

from sct_sdk.configs import choice, from_mapping, to_mapping
from sct_sdk.errors import ConfigError
from sct_sdk.files import read_text
from sct_sdk.prompts import PROMPT_STYLES
from sct_sdk.trainers import PIPELINE_FIELDS, check_objective

if TYPE_CHECKING:
    from sct_sdk import Sct

#: the embedded default, a file of this package
DEFAULT_FILE = "default.toml"


@dataclass(frozen=True)
class DomainConfig:
    """``name``: a built-in domain or a PDDL file.  With ``induce_model`` set, the domain is
    induced by that model from ``description`` (a text file) and ``demos`` (a JSON file of
    demonstrations, docs/induction.md) instead, and training problems are random walks from
    the demonstrated tasks."""

    name: str = "blocksworld"
    induce_model: str | None = None
    description: str | None = None
    demos: str | None = None
    max_repairs: int = 3

    def __post_init__(self) -> None:
        if self.induce_model and not self.demos:
            raise ConfigError("demos", "induction needs demonstrations (a JSON file, see docs/induction.md)")


@dataclass(frozen=True)
class ExtraData:
    """``[[data.extra]]``: ``n`` more training problems from the families of another registered suite
    of the run's domain (none held out, none equal to a held-out problem), drawn with lengths as
    those families draw them, e.g. ``bw-small-gather``'s towers for the tower building that
    ``bw-small``'s stack tasks are too few to teach."""

    suite: str
    n: int

    def __post_init__(self) -> None:
        if self.n < 1:
            raise ConfigError("n", f"must be at least 1, got {self.n}")


@dataclass(frozen=True)
class DataConfig:
    """The training build (``sct data build``); ``cot`` overrides the recipe's CoT writer (a
    registered one, ``none`` or ``tool-critique``: the pipeline checks it, ``sct_data.cot_names``).

    ``mix="domain"``: problems of the run's domain (the families of its registered suite
    ``suite``, by default the first suite of the domain; random walks for a domain without
    one, where ``suite`` and ``lengths`` do not apply), lengths in ``[min_length, max_length]``
    shared by ``buckets`` (``lengths="buckets"``) or as the families draw them (``"natural"``);
    ``"paper"``: the paper's Blocksworld mix (Hard, Reorder, Align; 5,805 training problems,
    scaled to ``n``), whose held-out share is the paper's.  ``n`` counts training problems;
    ``held_out`` is the held-out share of all.
    ``suboptimal``: share of targets that are the planner's plans instead of certified optimal
    ones; ``repeats``: training problems may repeat one another (never a held-out one);
    ``extra``: more training problems from other suites of the domain (``ExtraData``).
    """

    mix: str = choice("domain", "domain", "paper")
    n: int = 800
    held_out: float = 0.1
    cot: str | None = None
    suite: str | None = None
    lengths: str = choice("buckets", "buckets", "natural")
    min_length: int = 1
    max_length: int = 6
    buckets: tuple[int, ...] = (1, 0, 0, 0)
    suboptimal: float = 0.25
    repeats: bool = False
    workers: int = 2
    seed: int = 0
    extra: tuple[ExtraData, ...] = ()

    def __post_init__(self) -> None:
        if self.extra and self.mix != "domain":
            raise ConfigError("extra", "extra training problems go with mix = \"domain\" (the paper's mix is fixed; "
                                         "set data.extra = [] with it)")
        if self.n < 1:
            raise ConfigError("n", f"must be at least 1, got {self.n}")
        if not 0 < self.held_out < 1:
            raise ConfigError("held_out", f"{self.held_out} is not in (0, 1): the evaluation needs held-out problems")
        if len(self.buckets) != 4 or any(b < 0 for b in self.buckets) or not any(self.buckets):
            raise ConfigError("buckets", f"four non-negative weights (0-10, 10-20, 20-30, 30+), not {list(self.buckets)}")
        if self.workers < 1:
            raise ConfigError("workers", f"must be at least 1, got {self.workers}")

    @property
    def held_out_count(self) -> int:
        """How many held-out problems a ``domain`` mix draws besides the ``n`` training ones."""
        return held_out_for(self.n, self.held_out)


@dataclass(frozen=True)
class BaseModelConfig:
    """``path``: a Hugging Face causal-LM directory to start from; without one, a Llama model is
    built from scratch with a tokenizer trained on the training data (the other fields).

    ``prompt_style``: how tasks are put to the model in training and evaluation (recorded in
    the model directory); unset: ``compact`` for a model built here, else the style recorded
    in ``path`` or the paper's prompt.
    """

    path: str | None = None
    tokenizer: str = choice("word", "word", "bpe")
    vocab_size: int = 4096
    hidden_size: int = 192
    num_layers: int = 4
    num_heads: int = 4
    max_position_embeddings: int = 1024
    prompt_style: str | None = choice(None, *PROMPT_STYLES)
    seed: int = 0

    def __post_init__(self) -> None:
        if self.hidden_size % self.num_heads:
            raise ConfigError("num_heads", f"{self.num_heads} does not divide hidden_size {self.hidden_size}")


@dataclass(frozen=True)
class EvalConfig:
    """Evaluation of the base model and of the model after each stage (``sct eval``).

    ``n``: tasks per held-out entry; ``suites``: registered suites (or folders) to evaluate
    on besides the held-out split; ``models``: more models to compare (model strings);
    ``base``: evaluate the base model too (a model built from scratch is untrained: the
    embedded default leaves it out)."""

    n: int = 50
    suites: tuple[str, ...] = ()
    max_tokens: int = 160
    k: int = 5
    models: tuple[str, ...] = ()
    base: bool = True

    def __post_init__(self) -> None:
        if self.n < 1 or self.max_tokens < 1 or self.k < 1:
            raise ConfigError("n" if self.n < 1 else "max_tokens" if self.max_tokens < 1 else "k", "must be at least 1")


@dataclass(frozen=True)
class ArmConfig:
    """One arm of a comparison (``[[arms]]``): a model trained from the run's base model.

    ``recipe``: where its stages and CoT come from (``sct recipe list``); ``cot``: the CoT writer
    of its training data instead of the recipe's (or ``data.cot``'s); ``stages``: its stages
    instead of the recipe's, by label (``"sft"``, ``"dpo"``, ``"rl-cpo"``, ...).  Every arm
    trains on the same problems; arms whose CoT and leading stages agree share those models.
    """

    label: str
    recipe: str = "SCT"
    cot: str | None = None
    stages: tuple[str, ...] | None = None

    def __post_init__(self) -> None:
        if not self.label.strip():
            raise ConfigError("label", "an arm needs a label")


@dataclass(frozen=True)
class RunConfig:
    """The main job: ``recipe`` (``sct recipe list``) on ``domain``, and its evaluation.

    ``arms``: train several models side by side instead of the recipe's one (the paper's
    ablations from the same data and budget); ``recipe`` then names the run and its method.
    ``trainers``: the config's trainer tables as written, by kind (``[sft]`` is
    ``trainers["sft"]``); :func:`trainer_settings` makes them settings.
    """

    recipe: str = "SCT"
    teacher: str | None = None
    domain: DomainConfig = DomainConfig()
    data: DataConfig = DataConfig()
    base_model: BaseModelConfig = BaseModelConfig()
    eval: EvalConfig = EvalConfig()
    arms: tuple[ArmConfig, ...] = ()
    trainers: dict[str, dict[str, Any]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        labels = [arm.label for arm in self.arms]
        if len(set(labels)) < len(labels):
            raise ConfigError("arms", f"arm labels repeat: {', '.join(labels)}")
        held = self.data.held_out_count
        if self.data.mix == "domain" and held < self.eval.n:
            raise ConfigError("eval.n", f"the evaluation asks for {self.eval.n} held-out problems but the held-out "
                                        f"split has {held} (data.n {self.data.n} x data.held_out {self.data.held_out}); "
                                        "raise data.n or data.held_out, or lower eval.n")

    @classmethod
    def of(cls, data: dict[str, Any]) -> "RunConfig":
        """The config in a mapping (a file's top level): the sections of this class, and a table
        for each other name (a trainer's kind, checked by :func:`trainer_settings`)."""
        for key, value in data.items():
            if key not in SECTIONS and not isinstance(value, dict):
                raise ConfigError(key, f"unknown field (allowed: {', '.join(SECTIONS)}, or a table of a trainer kind)")
        values = {key: value for key, value in data.items() if key in SECTIONS}
        tables = {key: value for key, value in data.items() if key not in SECTIONS}
        return from_mapping(cls, {**values, "trainers": tables})

    def to_mapping(self, kinds: tuple[str, ...] = ()) -> dict[str, Any]:
        """The config as its file's mapping (trainer tables at the top), with an empty table for
        each of ``kinds`` the config leaves out."""
        mapping = to_mapping(self)
        tables = mapping.pop("trainers")
        return {**mapping, **{kind: {} for kind in kinds}, **tables}


#: the sections of a run config besides the trainer tables
SECTIONS = tuple(f.name for f in fields(RunConfig) if f.name != "trainers")


def trainer_settings(config: RunConfig, sct: "Sct") -> dict[str, Any]:
    """The settings of every trainer registered on ``sct``, by kind: the config's table of that
    kind over the trainer's defaults, every field checked; the pipeline's fields (``model``,
    ``data``, ``output_dir``) are blank here, the pipeline sets them for each stage."""
    kinds = [trainer.kind for trainer in sct.trainers]
    for kind in config.trainers:
        if kind not in kinds:
            raise ConfigError(kind, f"unknown field (allowed: {', '.join(SECTIONS)}, or a table of a trainer kind: "
                                    f"{', '.join(kinds) or 'none registered'})")
    out = {}
    for trainer in sct.trainers:
        table = config.trainers.get(trainer.kind, {})
        for name in PIPELINE_FIELDS:
            if name in table:
                raise ConfigError(f"{trainer.kind}.{name}", "is set by the pipeline; leave it out of the config")
        blank = dict.fromkeys(PIPELINE_FIELDS, "")
        settings = from_mapping(trainer.settings_type, {**table, **blank}, f"{trainer.kind}.")
        check_objective(trainer, settings, sct, prefix=f"{trainer.kind}.")
        out[trainer.kind] = settings
    return out


def default_text() -> str:
    """The embedded default config, as TOML (``sct run --show-default``)."""
    return read_text(Path(__file__).with_name(DEFAULT_FILE))


def _default_for(overrides: dict[str, Any]) -> dict[str, Any]:
    """The embedded default under ``overrides``: its extra training problems are Blocksworld towers,
    so they go when the overrides train on another domain or on the paper's mix (unless they set
    ``data.extra`` themselves)."""
    default = tomllib.loads(default_text())
    domain, data = overrides.get("domain", {}), overrides.get("data", {})
    own = {"name": DomainConfig.name, "induce_model": DomainConfig.induce_model, **default.get("domain", {})}
    elsewhere = any(key in domain and domain[key] != own[key] for key in ("name", "induce_model"))
    if "extra" not in data and (elsewhere or data.get("mix", "domain") != "domain"):
        default["data"]["extra"] = []
    return default


def load_run_config(path: str | None, overrides: dict[str, Any] | None = None) -> RunConfig:
    """The run config in ``path`` (default: the embedded default) with ``overrides`` merged on top.

    Fields a file leaves out take the dataclass defaults: for the trainer tables the trainer's
    settings (the paper's), for the other tables the embedded default's values.
    """
    from sct_sdk.configs import merge, read_config_file
    from sct_sdk.errors import SctError

    overrides = overrides or {}
    data = merge(read_config_file(path) if path else _default_for(overrides), overrides)
    try:
        return RunConfig.of(data)
    except SctError as exc:
        if not path:
            raise
        raise SctError(f"{path}: {exc}") from None

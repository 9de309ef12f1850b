"""``sct train sft|rl|dpo --config FILE`` and ``sct recipe list``."""

from __future__ import annotations

import json
import tomllib
from typing import TYPE_CHECKING, Any

import click

from sct_sdk.errors import SctError

if TYPE_CHECKING:
    from sct_sdk import Sct
    from sct_sdk.trainers import Trainer, TrainResult


def parse_overrides(pairs: tuple[str, ...]) -> dict[str, Any]:
    """``--set field=value`` pairs; values in TOML syntax (``1e-5``, ``true``, ``"text"``), bare
    words as strings; dotted fields set nested tables (``sampling.temperature=0.7``)."""
    out: dict[str, Any] = {}
    for pair in pairs:
        field, sep, text = pair.partition("=")
        if not sep or not field.strip():
            raise SctError(f"--set {pair!r}: write FIELD=VALUE")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        *parents, leaf = field.strip().split(".")
        table = out
        for parent in parents:
            table = table.setdefault(parent, {})
        table[leaf] = value
    return out


@click.group("train")
def train_group() -> None:
    """Train a model: SFT, RL (CPO, LCCS, success) or DPO, from a config file."""


HELP = {
    "sft": "Supervised fine-tuning on the assistant turns of a dataset (loss on the answer only).",
    "rl": "Online RL with GRPO on rewards from the domain (objective cpo, or X for a registered reward "
          "function X_reward: lccs, success, ...).",
    "dpo": "DPO on pairs of validated and failed samples mined from the model.",
}
HELP_TAIL = ("\n\nWrites OUTPUT_DIR/final (the model), OUTPUT_DIR/train.json and checkpoints; a killed run "
             "resumes from its last checkpoint when run again.  Prints the model folder.  Exit status 2: "
             "a config error (naming the field) or unusable data or model.")


def _train_command(kind: str):
    @click.command(kind, help=HELP[kind] + HELP_TAIL)
    @click.option("--config", "config_file", type=click.Path(dir_okay=False), required=True,
                  help="TOML or JSON file of the trainer's settings (see configs/ and docs/training.md).")
    @click.option("--set", "overrides", multiple=True, metavar="FIELD=VALUE",
                  help="Override a config field (TOML value syntax). Repeatable.")
    @click.option("--json", "as_json", is_flag=True, help="Print the training summary as JSON.")
    def command(config_file, overrides, as_json):
        from sct_sdk import default_sct
        from sct_sdk.configs import from_mapping, merge, read_config_file
        from sct_sdk.trainers import check_objective

        sct = default_sct()
        trainer = sct.trainers.get(kind)
        data = merge(read_config_file(config_file), parse_overrides(overrides))
        try:
            settings = from_mapping(trainer.settings_type, data)
            check_objective(trainer, settings, sct)
        except SctError as exc:
            raise SctError(f"{config_file}: {exc}") from None
        result = run_training(sct, trainer, settings)
        if as_json:
            click.echo(json.dumps({k: v for k, v in result.to_json().items() if k != "log"}, indent=2, default=str))
        else:
            click.echo(result.model)

    return command


def run_training(sct: "Sct", trainer: "Trainer", settings: Any) -> "TrainResult":
    """Run one trainer with its progress on stderr."""
    from rich.console import Console

    from sct_sdk.progress import show_progress

    console = Console(stderr=True)
    kind = trainer.kind
    with show_progress(sct, console, info=True):
        task = sct.progress(kind, unit="step")
        result = trainer.train(settings, sct, task)
        task.finish()
    rate = result.throughput["tokens_per_second"]
    console.print(f"{kind}: {result.global_step} steps, {rate or 0:.0f} tokens/s; model in {result.model}",
                  markup=False, highlight=False, soft_wrap=True)
    return result


for _kind in HELP:
    train_group.add_command(_train_command(_kind))


@click.group("recipe")
def recipe_group() -> None:
    """The training recipes (rows of the paper's tables) that 'sct run --recipe' runs."""


@recipe_group.command("list")
@click.option("--json", "as_json", is_flag=True, help="Print the recipes as JSON.")
def recipe_list(as_json: bool) -> None:
    """List every registered recipe: its training data, stages and inference method."""
    from dataclasses import asdict

    from rich.console import Console
    from rich.table import Table

    from sct_sdk import default_sct

    recipes = list(default_sct().recipes)
    if as_json:
        click.echo(json.dumps([asdict(r) for r in recipes], indent=2))
        return
    table = Table(title="sct recipes")
    for column in ("name", "data (CoT)", "stages", "method", "description"):
        table.add_column(column)
    for r in recipes:
        cot = "-" if r.cot is None else (f"llm ({r.cot_author})" if r.cot == "llm" else r.cot)
        table.add_row(r.name, cot, " -> ".join(s.label for s in r.stages) or "-", r.method, r.description)
    Console().print(table)

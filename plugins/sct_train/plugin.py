"""Hook implementations of the sct_train plugin: the trainers, the paper's recipes, ``sct train``,
``sct recipe``."""

from __future__ import annotations

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


@hookimpl
def sct_register_trainers(sct, register):
    from .trainers import TRAINERS

    for trainer in TRAINERS:
        register(trainer)


@hookimpl
def sct_register_recipes(sct, register):
    from .recipes import PAPER_RECIPES

    for recipe in PAPER_RECIPES:
        register(recipe)


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "train", "sct_train.cli:train_group", "Train a model: SFT, RL (CPO, LCCS, success) or DPO, from a config file."))
    cli.add_command(lazy_command(
        "recipe", "sct_train.cli:recipe_group",
        "The training recipes (rows of the paper's tables) that 'sct run --recipe' runs."))

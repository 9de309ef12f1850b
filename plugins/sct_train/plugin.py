"""Hook implementations of the sct_train plugin: the trainers, the paper's recipes, ``sct train``,
``sct recipe``."""

from __future__ import annotations

from sct_sdk import hookimpl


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
    from .cli import recipe_group, train_group

    cli.add_command(train_group)
    cli.add_command(recipe_group)

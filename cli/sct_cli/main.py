"""The ``sct`` command-line interface."""

import click


@click.group()
def cli() -> None:
    """sct: teach language models to plan from symbolic domains."""


def main() -> None:
    cli()

"""Hook implementations of the sct_data plugin: the ``random-walk`` problem sampler and
``sct data``."""

from __future__ import annotations

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


@hookimpl
def sct_register_problem_samplers(sct, register):
    from .walk import RandomWalkSampler

    register(RandomWalkSampler(sct))


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "data", "sct_data.cli:data_group",
        "Training data: sample problems, plan them, write chain-of-thought chat datasets."))

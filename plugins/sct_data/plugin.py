"""Hook implementations of the sct_data plugin: the ``random-walk`` problem sampler and
``sct data``."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_problem_samplers(sct, register):
    from .walk import RandomWalkSampler

    register(RandomWalkSampler(sct))


@hookimpl
def sct_register_commands(cli):
    from .cli import data_group

    cli.add_command(data_group)

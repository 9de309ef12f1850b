"""Hook implementations of the sct_rewards plugin."""

from __future__ import annotations

from sct_sdk import hookimpl


@hookimpl
def sct_register_reward_functions(sct, register):
    from .functions import DomainRewards

    for function in DomainRewards(sct).functions():
        register(function)

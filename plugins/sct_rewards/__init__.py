"""sct_rewards: reward and cost functions computed from the domain (trl signature).

``DomainRewards(sct)`` builds the paper's RL signals (section 4.4) as trl reward functions:
``goal_fraction_reward`` (R), ``success_reward``, ``constraint_cost`` (C) and
``lccs_reward`` (the SCT_LCCS ablation).  See docs/rewards.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "DomainRewards": "functions",
    "forced_cost": "functions",
    "lccs_length": "lccs",
    "lccs_ratio": "lccs",
    "TaskCache": "tasks",
}

if TYPE_CHECKING:
    from .functions import DomainRewards, forced_cost
    from .lccs import lccs_length, lccs_ratio
    from .tasks import TaskCache

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["DomainRewards", "TaskCache", "forced_cost", "lccs_length", "lccs_ratio"]

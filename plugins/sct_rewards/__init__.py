"""sct_rewards: reward and cost functions computed from the domain (trl signature).

``DomainRewards(sct)`` builds the paper's RL signals (section 4.4) as trl reward functions:
``goal_fraction_reward`` (R), ``success_reward``, ``constraint_cost`` (C) and
``lccs_reward`` (the SCT_LCCS ablation).  See docs/rewards.md.
"""

from .functions import DomainRewards, forced_cost
from .lccs import lccs_length, lccs_ratio
from .tasks import TaskCache

__all__ = ["DomainRewards", "TaskCache", "forced_cost", "lccs_length", "lccs_ratio"]

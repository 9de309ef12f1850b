"""Time and memory limits, checked every few hundred search steps.

The clock and the process's memory are the run's :class:`~sct_sdk.budget.Budget` (one
deadline from the start of the run, parsing and grounding included); the stored search
nodes are bounded on top, from the same memory limit.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass

from sct_sdk.budget import MEMORY, Budget, LimitExceeded
from sct_sdk.planners import SolveStatus

#: Rough bytes one stored search state costs (bitset int, table entries, parent pointers);
#: an open-list entry counts as 2/5 of a state (measured with tracemalloc, see tests).
NODE_OVERHEAD_BYTES = 260


@dataclass(frozen=True)
class LimitReached:
    """Why a search stopped early: the status to report, a message and the phase."""

    status: SolveStatus
    message: str
    phase: str = "search"


class Limits:
    """A deadline and a bound on stored search nodes derived from a memory budget in MiB.

    With ``budget`` (the run's), its deadline and memory limit count; else a budget of its own
    from ``timeout_s`` and ``memory_limit_mb`` starting at ``started`` (default: now)."""

    def __init__(self, timeout_s: float | None, memory_limit_mb: int | None, n_atoms: int,
                 started: float | None = None, budget: Budget | None = None):
        if budget is None:
            start = time.perf_counter() if started is None else started
            budget = Budget(timeout_s, None, started=start)  # the node bound stands for the memory
        self.budget = budget
        self.deadline = budget.deadline
        self.memory_limit_mb = memory_limit_mb if memory_limit_mb is not None else budget.memory_limit_mb
        self.per_node = NODE_OVERHEAD_BYTES + n_atoms // 8
        self.max_nodes = None if self.memory_limit_mb is None else self.memory_limit_mb * 1024 * 1024 // self.per_node

    def capped(self, max_nodes: int) -> Limits:
        """These limits with at most ``max_nodes`` stored search nodes (a bounded extra search)."""
        capped = copy.copy(self)
        capped.max_nodes = max_nodes if self.max_nodes is None else min(self.max_nodes, max_nodes)
        return capped

    def exceeded(self, stored_nodes: int) -> LimitReached | None:
        """Which limit the search is past, if any."""
        stop = self.budget.exceeded()
        if stop is None and self.max_nodes is not None and stored_nodes > self.max_nodes:
            mb = stored_nodes * self.per_node / (1024 * 1024)
            stop = LimitExceeded(MEMORY, "search", self.budget.elapsed(), limit_mb=self.memory_limit_mb, used_mb=mb,
                                 detail=f"about {mb:.0f} MB in {stored_nodes} stored search nodes")
        if stop is None:
            return None
        return LimitReached(SolveStatus(stop.status), str(stop), stop.phase or "search")

"""Time and memory limits, checked every few hundred search steps."""

from __future__ import annotations

import time
from dataclasses import dataclass

from sct_sdk.planners import SolveStatus

#: Rough bytes one stored search state costs (bitset int, table entries, parent pointers);
#: an open-list entry counts as 2/5 of a state (measured with tracemalloc, see tests).
NODE_OVERHEAD_BYTES = 260


@dataclass(frozen=True)
class LimitReached:
    """Why a search stopped early: the status to report and a message."""

    status: SolveStatus
    message: str


class Limits:
    """A deadline and a bound on stored search nodes derived from a memory budget in MiB."""

    def __init__(self, timeout_s: float | None, memory_limit_mb: int | None, n_atoms: int,
                 started: float | None = None):
        start = time.perf_counter() if started is None else started
        self.deadline = None if timeout_s is None else start + timeout_s
        per_node = NODE_OVERHEAD_BYTES + n_atoms // 8
        self.max_nodes = None if memory_limit_mb is None else memory_limit_mb * 1024 * 1024 // per_node

    def exceeded(self, stored_nodes: int) -> LimitReached | None:
        """Which limit the search is past, if any."""
        if self.deadline is not None and time.perf_counter() > self.deadline:
            return LimitReached(SolveStatus.TIMEOUT, "time limit reached")
        if self.max_nodes is not None and stored_nodes > self.max_nodes:
            return LimitReached(SolveStatus.MEMORY, f"memory limit reached ({stored_nodes} stored search nodes)")
        return None

"""Token usage and latency of every model call, in memory and optionally as a JSONL file."""

from __future__ import annotations

import json
import threading
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class CallUsage:
    """One ``chat`` call: tokens, wall time, attempts made, and whether the cache answered."""

    model: str
    prompt_tokens: int
    completion_tokens: int
    latency_s: float
    attempts: int
    cached: bool
    request_key: str

    @property
    def total_tokens(self) -> int:
        return self.prompt_tokens + self.completion_tokens


class UsageLog:
    """The ``CallUsage`` records of one model; appended to ``path`` (JSONL) when given."""

    def __init__(self, path: str | Path | None = None):
        self.path = Path(path) if path is not None else None
        self.calls: list[CallUsage] = []
        self._lock = threading.Lock()

    def record(self, call: CallUsage) -> None:
        with self._lock:
            self.calls.append(call)
            if self.path is not None:
                self.path.parent.mkdir(parents=True, exist_ok=True)
                with open(self.path, "a", encoding="utf-8") as f:
                    f.write(json.dumps(asdict(call), sort_keys=True) + "\n")

    def totals(self) -> dict[str, Any]:
        """Calls, cache hits, tokens (paid: not counting cache hits) and summed latency."""
        with self._lock:
            calls = list(self.calls)
        paid = [c for c in calls if not c.cached]
        return {
            "calls": len(calls),
            "cached": len(calls) - len(paid),
            "prompt_tokens": sum(c.prompt_tokens for c in paid),
            "completion_tokens": sum(c.completion_tokens for c in paid),
            "latency_s": sum(c.latency_s for c in calls),
        }

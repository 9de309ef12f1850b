"""An on-disk cache of model responses, one JSON file per request, so a rerun pays nothing.

The key is the SHA-256 of the canonical request (model, messages, options, without
credentials or connection settings) and the request's occurrence number within the run:
the third identical request of a run (a third sample at temperature 0.6, say) gets the
third stored reply, so resuming keeps the samples a run drew and sampling stays sampling.
"""

from __future__ import annotations

import hashlib
import json
import os
import threading
from collections import Counter
from pathlib import Path
from typing import Any

#: request options that say where and how to send a call, not what is asked
TRANSPORT_OPTIONS = frozenset({"api_key", "api_base", "base_url", "api_version", "timeout", "max_retries",
                               "num_retries", "extra_headers", "headers", "organization"})


def request_key(model: str, messages: list[dict[str, Any]], options: dict[str, Any]) -> str:
    """The SHA-256 of the canonical JSON of a request."""
    semantic = {k: v for k, v in options.items() if k not in TRANSPORT_OPTIONS}
    canonical = json.dumps({"model": model, "messages": messages, "options": semantic},
                           sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str)
    return hashlib.sha256(canonical.encode("utf-8")).hexdigest()


class ResponseCache:
    """Responses (as JSON dicts) under ``directory/ab/abcdef...-N.json``; writes are atomic."""

    def __init__(self, directory: str | Path):
        self.directory = Path(directory)
        self._seen: Counter[str] = Counter()
        self._lock = threading.Lock()

    def slot(self, key: str) -> Path:
        """The file for the next occurrence of ``key`` in this run."""
        with self._lock:
            occurrence = self._seen[key]
            self._seen[key] += 1
        return self.directory / key[:2] / f"{key}-{occurrence}.json"

    @staticmethod
    def read(path: Path) -> dict[str, Any] | None:
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None  # absent, or cut short by a crash: ask again

    @staticmethod
    def write(path: Path, response: dict[str, Any]) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.{threading.get_ident()}.tmp")
        tmp.write_text(json.dumps(response, ensure_ascii=False), encoding="utf-8")
        os.replace(tmp, path)

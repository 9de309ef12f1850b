"""Requests that arrive together are generated together: a continuous micro-batcher.

While the model generates one batch, new requests queue; the next batch takes the oldest
request and every queued one with the same options (up to ``max_batch``), so no request
waits for a timer.  Seeded requests run alone (their seed must give what it gives alone).
A batch that fails on a bad request is retried one request at a time, so each caller gets
its own answer or its own error.
"""

from __future__ import annotations

import asyncio
import json
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .local import HFModel


@dataclass
class _Job:
    messages: list[dict[str, Any]]
    options: dict[str, Any]
    key: str
    future: asyncio.Future = field(repr=False)


class Batcher:
    """Serves ``model.chat`` calls from an asyncio loop, batching compatible ones."""

    def __init__(self, model: "HFModel", max_batch: int = 16):
        self.model = model
        self.max_batch = max_batch
        self.batch_sizes: list[int] = []  # one entry per generate call, for /health and tests
        self._pending: deque[_Job] = deque()
        self._wakeup = asyncio.Event()
        self._worker: asyncio.Task | None = None

    def start(self) -> None:
        self._worker = asyncio.get_running_loop().create_task(self._run())

    async def stop(self) -> None:
        if self._worker is not None:
            self._worker.cancel()
            await asyncio.gather(self._worker, return_exceptions=True)

    async def chat(self, messages: list[dict[str, Any]], **options: Any) -> Any:
        """``model.chat(messages, **options)``, possibly generated in a batch with others."""
        key = json.dumps(options, sort_keys=True, default=str) if options.get("seed") is None else None
        future = asyncio.get_running_loop().create_future()
        self._pending.append(_Job(messages, options, key or f"alone-{id(future)}", future))
        self._wakeup.set()
        return await future

    def _next_batch(self) -> list[_Job]:
        key = self._pending[0].key
        batch = [job for job in self._pending if job.key == key][: self.max_batch]
        for job in batch:
            self._pending.remove(job)
        return batch

    async def _run(self) -> None:
        from starlette.concurrency import run_in_threadpool

        while True:
            if not self._pending:
                self._wakeup.clear()
                await self._wakeup.wait()
                continue
            batch = self._next_batch()
            self.batch_sizes.append(len(batch))
            try:
                conversations = [job.messages for job in batch]
                replies = await run_in_threadpool(self.model.chat_batch, conversations, **batch[0].options)
            except Exception as exc:
                if len(batch) == 1:
                    _settle(batch[0].future, error=exc)
                else:  # find whose request it was: each alone
                    for job in reversed(batch):
                        job.key = f"alone-{id(job.future)}"
                        self._pending.appendleft(job)
                continue
            for job, reply in zip(batch, replies):
                _settle(job.future, reply)


def _settle(future: asyncio.Future, value: Any = None, error: BaseException | None = None) -> None:
    if future.done():  # the client went away
        return
    if error is not None:
        future.set_exception(error)
    else:
        future.set_result(value)

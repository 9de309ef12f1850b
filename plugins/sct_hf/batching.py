"""Requests that arrive together are generated together: a continuous micro-batcher.

Each request is encoded (chat template, tokeniser, context check) in a worker thread as it
arrives, while the model generates others; then it queues.  While the model generates one
batch, new requests queue; the next batch takes the oldest request and every queued one with
the same options (up to ``max_batch``), so no request waits for a timer.  Seeded requests run
alone (their seed must give what it gives alone).  A batch that fails is retried one request
at a time, so each caller gets its own answer or its own error.  A request whose caller gives
up (its task is cancelled) leaves the queue, or has its rows ended in the running batch.
"""

from __future__ import annotations

import asyncio
import json
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from .stopping import Listener

if TYPE_CHECKING:
    from .local import HFModel, Prompt


@dataclass
class _Job:
    prompt: "Prompt"
    options: dict[str, Any]
    key: str
    listener: Listener
    future: asyncio.Future = field(repr=False)


class Batcher:
    """Serves ``model`` from an asyncio loop, batching compatible requests."""

    def __init__(self, model: "HFModel", max_batch: int = 16):
        self.model = model
        self.max_batch = max_batch
        self.batch_sizes: list[int] = []  # one entry per generate call, for /health and tests
        self.cancelled = 0  # requests given up by their callers, for /health and tests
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
        return await self.generate(await self.encode(messages, **options), **options)

    async def encode(self, messages: list[dict[str, Any]], **options: Any) -> "Prompt":
        """``model.encode`` in a worker thread: a long prompt does not hold up the loop or the model."""
        from starlette.concurrency import run_in_threadpool

        return await run_in_threadpool(self.model.encode, messages, **options)

    async def generate(self, prompt: "Prompt", on_text: Callable[[int, str], None] | None = None,
                       **options: Any) -> Any:
        """The reply to an encoded ``prompt``, generated in the next batch with the same options;
        ``on_text(choice_index, delta)`` (called on this loop) receives its text as it grows."""
        loop = asyncio.get_running_loop()
        listener = Listener()
        if on_text is not None:
            listener.on_text = lambda index, delta: loop.call_soon_threadsafe(on_text, index, delta)
        key = json.dumps(options, sort_keys=True, default=str) if options.get("seed") is None else None
        future = loop.create_future()
        job = _Job(prompt, options, key or f"alone-{id(future)}", listener, future)
        self._pending.append(job)
        self._wakeup.set()
        try:
            return await future
        except asyncio.CancelledError:
            self.cancelled += 1
            listener.cancelled.set()  # ends its rows if they are being generated
            if job in self._pending:
                self._pending.remove(job)
            raise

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
                replies = await run_in_threadpool(self.model.generate_batch, [job.prompt for job in batch],
                                                  [job.listener for job in batch], **batch[0].options)
            except Exception as exc:
                if len(batch) == 1:
                    _settle(batch[0].future, error=exc)
                else:  # find whose request it was: each alone
                    for job in reversed([job for job in batch if not job.future.done()]):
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

"""``LiteLLMModel``: any litellm model string as a ``LanguageModel``, with retries, a response
cache, bounded-concurrency batches and per-call usage records."""

from __future__ import annotations

import asyncio
import os
import re
import threading
import time
from functools import cached_property
from pathlib import Path
from typing import Any, Coroutine

from sct_sdk.errors import SctError
from sct_sdk.replies import field

from .cache import ResponseCache, request_key
from .check import check_model, missing_keys
from .retry import RetryPolicy, is_retryable
from .usage import CallUsage, UsageLog
from .runtime import litellm as load_litellm


#: the API key sent to a self-hosted server when none is configured (vLLM's convention)
NO_KEY = "EMPTY"


class ModelCallError(SctError):
    """A model call that failed for good (after the retries, or at once for a non-transient error)."""


class LiteLLMModel:
    """A chat model reached through ``litellm.completion``.

    ``spec`` is a litellm model string (``openai/gpt-4o-mini``, ``ollama/llama3``,
    ``openai/NAME`` with ``api_base`` for an OpenAI-compatible server, ...).  ``options`` are
    defaults for every call (``temperature``, ``max_tokens``, ...).  With ``cache_dir`` each
    distinct request is paid for once across runs; ``usage`` records every call.
    """

    def __init__(
        self,
        spec: str,
        *,
        api_base: str | None = None,
        api_key: str | None = None,
        cache_dir: str | Path | None = None,
        usage_log: str | Path | None = None,
        max_retries: int = 5,
        backoff: float = 0.5,
        max_backoff: float = 30.0,
        timeout: float = 600.0,
        **options: Any,
    ):
        self.name = spec
        self.spec = spec
        self.api_base = api_base
        self.api_key = api_key
        self.timeout = timeout
        self.options = options
        self.retry = RetryPolicy(max_retries, backoff, max_backoff)
        self.cache = ResponseCache(cache_dir) if cache_dir is not None else None
        self.usage = UsageLog(usage_log)
        #: the prompt style the serving sct server lists for the model (set by ``check``), else ``None``
        self.prompt_style: str | None = None
        #: prompt and reply tokens the server lists for the model (set by ``check``), else ``None``
        self.context_length: int | None = None

    def __repr__(self) -> str:
        return f"LiteLLMModel({self.spec!r}, api_base={self.api_base!r})"

    def check(self, probe_timeout: float = 5.0) -> dict[str, Any]:
        """Validate the model string, credentials and server before work starts (``ModelConfigError``)."""
        found = check_model(self.spec, api_key=self.api_key, api_base=self.api_base, timeout=probe_timeout)
        self.prompt_style, self.context_length = found["prompt_style"], found["context_length"]
        return found

    # --- one call --------------------------------------------------------------------------
    def _request(self, messages: list[dict], options: dict[str, Any]) -> dict[str, Any]:
        merged = {**self.options, **options}
        return {"model": self.spec, "messages": messages, **merged}

    @cached_property
    def _transport(self) -> dict[str, Any]:
        """Where and how to send calls; max_retries=0 so the OpenAI client never retries behind
        our back (attempts are counted here)."""
        transport: dict[str, Any] = {"timeout": self.timeout, "max_retries": 0}
        if self.api_base is not None:
            transport["api_base"] = self.api_base
            if self.api_key is None and missing_keys(self.spec, None, self.api_base):
                transport["api_key"] = NO_KEY  # self-hosted servers (vLLM, sct serve, ...) need none
        if self.api_key is not None:
            transport["api_key"] = self.api_key
        return transport

    def _cached(self, request: dict[str, Any]) -> tuple[str, Path | None, Any]:
        options = {k: v for k, v in request.items() if k not in ("model", "messages")}
        key = request_key(self.spec, request["messages"], options)
        if self.cache is None:
            return key, None, None
        slot = self.cache.slot(key)
        stored = self.cache.read(slot)
        return key, slot, _response(stored) if stored is not None else None

    def _finish(self, key: str, slot: Path | None, response: Any, started: float, attempts: int, cached: bool) -> Any:
        if slot is not None and not cached:
            self.cache.write(slot, response.model_dump())  # type: ignore[union-attr]
        usage = field(response, "usage")
        self.usage.record(
            CallUsage(
                model=self.spec,
                prompt_tokens=int(field(usage, "prompt_tokens") or 0),
                completion_tokens=int(field(usage, "completion_tokens") or 0),
                latency_s=time.perf_counter() - started,
                attempts=attempts,
                cached=cached,
                request_key=key,
            )
        )
        return response

    def chat(self, messages: list[dict], **options: Any) -> Any:
        """One chat completion (litellm's ``ModelResponse``); see ``LanguageModel``: ``achat``
        run to its end on the background loop (see ``_run``)."""
        return _run(self.achat(messages, **options))

    async def achat(self, messages: list[dict], **options: Any) -> Any:
        """``chat`` for asyncio (``litellm.acompletion``), retrying transient failures."""
        litellm = load_litellm()

        started = time.perf_counter()
        request = self._request(messages, options)
        key, slot, hit = self._cached(request)
        if hit is not None:
            return self._finish(key, slot, hit, started, 0, True)
        attempt = 0
        while True:
            attempt += 1
            try:
                response = await litellm.acompletion(**request, **self._transport)
            except Exception as exc:  # litellm's exceptions; _next_delay re-raises the final ones
                await asyncio.sleep(self._next_delay(attempt, exc))
                continue
            return self._finish(key, slot, response, started, attempt, False)

    def _next_delay(self, attempt: int, exc: Exception) -> float:
        """The wait before the next attempt; raises when ``exc`` ends the call."""
        if not is_retryable(exc):
            raise ModelCallError(f"model '{self.spec}': {_describe(exc)}") from exc
        if attempt > self.retry.max_retries:
            raise ModelCallError(
                f"model '{self.spec}': still failing after {attempt} attempt{'s' if attempt > 1 else ''}: "
                f"{_describe(exc)}"
            ) from exc
        return self.retry.delay(attempt, exc)

    # --- many calls ------------------------------------------------------------------------
    async def abatch(self, conversations: list[list[dict]], *, concurrency: int = 8, return_exceptions: bool = False,
                     **options: Any) -> list[Any]:
        """Responses to every conversation, in order, with at most ``concurrency`` in flight.

        A call that fails for good raises its ``ModelCallError`` (the others still finish and
        are cached); with ``return_exceptions`` the error takes that call's place in the list.
        """
        if concurrency < 1:
            raise ValueError(f"concurrency must be at least 1, got {concurrency}")
        gate = asyncio.Semaphore(concurrency)

        async def one(messages: list[dict]) -> Any:
            async with gate:
                return await self.achat(messages, **options)

        tasks = [asyncio.ensure_future(one(m)) for m in conversations]
        results = await asyncio.gather(*tasks, return_exceptions=True)
        if not return_exceptions:
            failed = next((r for r in results if isinstance(r, BaseException)), None)
            if failed is not None:
                raise failed
        return list(results)

    def batch(self, conversations: list[list[dict]], *, concurrency: int = 8, return_exceptions: bool = False,
              **options: Any) -> list[Any]:
        """``abatch`` from synchronous code (on the background loop, see ``_run``)."""
        return _run(self.abatch(conversations, concurrency=concurrency, return_exceptions=return_exceptions,
                                **options))


#: the process's background event loop (and the process it belongs to); see ``_run``
_LOOP: tuple[int, asyncio.AbstractEventLoop] | None = None
_LOOP_LOCK = threading.Lock()


def _background_loop() -> asyncio.AbstractEventLoop:
    """The event loop the synchronous methods run on: one per process, on a daemon thread, so
    that litellm's loop-bound state (HTTP clients, its logging worker) always meets the same loop."""
    global _LOOP
    with _LOOP_LOCK:
        if _LOOP is None or _LOOP[0] != os.getpid():  # none yet, or inherited by a forked child
            loop = asyncio.new_event_loop()
            threading.Thread(target=loop.run_forever, name="sct-litellm", daemon=True).start()
            _LOOP = (os.getpid(), loop)
        return _LOOP[1]


def _run(coroutine: Coroutine[Any, Any, Any]) -> Any:
    """The result of ``coroutine`` for synchronous code: it runs on the background loop while
    the calling thread waits, so callers on any thread, even one running an event loop of its
    own (a server's handler), share one loop; an interrupted wait cancels the coroutine."""
    future = asyncio.run_coroutine_threadsafe(coroutine, _background_loop())
    try:
        return future.result()
    except BaseException:
        future.cancel()
        raise


def _response(stored: dict[str, Any]) -> Any:
    litellm = load_litellm()

    return litellm.ModelResponse(**stored)


def _describe(exc: Exception) -> str:
    """``Class: first line of the message``, without the class prefixes litellm repeats in it."""
    lines = str(exc).strip().splitlines()
    text = _PREFIXES.sub("", lines[0]) if lines else ""
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


#: "litellm.InternalServerError: InternalServerError: OpenAIException - " and the like
_PREFIXES = re.compile(r"^(?:(?:litellm\.)?\w+(?:Error|Exception|Timeout)(?::| -) *)+")

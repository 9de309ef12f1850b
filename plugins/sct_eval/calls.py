"""Model calls: many at once, each with a deadline, every outcome a ``Reply`` (never an exception).

Each call is ``model.chat(messages, **options)`` on its own daemon thread, at most
``concurrency`` at once, so a model that blocks (litellm, an HTTP server, a local model behind a
lock) is called concurrently and each reply is logged the moment it arrives.  A call that
raises, returns something that is not a chat completion, or outlives its deadline becomes a
``Reply`` with ``error`` set; the evaluation scores it ``model-error`` and goes on.  A call
past its deadline is abandoned: its thread runs on in the background (a Python thread cannot
be stopped) and whatever it returns later is ignored, so one hung request never holds up the
others; the model's own client timeout, if it has one, ends the request itself.

A model that generates batches in-process (``chat_batch(conversations, **options)`` and an
integer ``max_batch``, as ``sct_hf.HFModel``) gets the calls in batches instead: up to
``max_batch`` calls of similar prompt length, one ``chat_batch`` call per batch, which is one
job of the above (a thread, a deadline).  A batch past its deadline gives every one of its
calls the timeout reply; a batch that raises is run again one call at a time (``model.chat``),
so each call gets its own answer or its own error.

The models' ``batch`` methods are not used: litellm's fails the whole batch when one call
fails and returns only when the slowest call is done, where one thread per call isolates
failures and lets every record be written (and survive a kill) as soon as it is ready.

An exception that is not an ``Exception`` (``KeyboardInterrupt``, ``SystemExit``, ...) raised
by the model on a worker thread is raised again by ``run_calls``: it ends the run.
"""

from __future__ import annotations

import queue
import threading
import time
from collections import deque
from dataclasses import dataclass, replace
from dataclasses import field as dataclass_field
from typing import Any, Iterable, Iterator

from sct_sdk.errors import SctError
from sct_sdk.replies import field


@dataclass(frozen=True)
class Call:
    """One chat request; ``key`` says what it is for."""

    key: Any
    messages: list[dict]
    #: options for this call alone, over the run's (``model.chat`` only: never batched)
    options: dict[str, Any] = dataclass_field(default_factory=dict)


@dataclass(frozen=True)
class Reply:
    """What came back for one call."""

    content: str | None
    completion_tokens: int | None = None
    prompt_tokens: int | None = None
    finish_reason: str | None = None
    error: str | None = None  # set when the call failed; ``content`` is then ``None``
    latency_s: float = 0.0
    #: a tool loop's record (rounds, why it stopped, every tool call), for ``tool-critique``
    agent: dict[str, Any] | None = None


def _count(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 0 else None


def reply_from_response(response: Any, latency_s: float = 0.0) -> Reply:
    """Read an OpenAI-style chat completion (a ``Reply`` is taken as it is); anything else is a
    ``Reply`` with an error."""
    if isinstance(response, Reply):
        return replace(response, latency_s=latency_s)
    choices = field(response, "choices")
    if not choices:
        return Reply(None, error=f"malformed response (no choices): {str(response)[:200]!r}", latency_s=latency_s)
    choice = choices[0]
    content = field(field(choice, "message"), "content")
    if content is not None and not isinstance(content, str):
        return Reply(None, error=f"malformed response (content is {type(content).__name__})", latency_s=latency_s)
    usage = field(response, "usage")
    return Reply(
        content if content is not None else "",
        completion_tokens=_count(field(usage, "completion_tokens")),
        prompt_tokens=_count(field(usage, "prompt_tokens")),
        finish_reason=field(choice, "finish_reason"),
        latency_s=latency_s,
    )


def error_reply(exc: BaseException, latency_s: float = 0.0) -> Reply:
    message = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return Reply(None, error=f"{type(exc).__name__}: {message}"[:500], latency_s=latency_s)


def batch_size(model: Any) -> int | None:
    """The model's ``max_batch`` when it generates batches (has ``chat_batch``), else ``None``."""
    size = getattr(model, "max_batch", None)
    if not callable(getattr(model, "chat_batch", None)) or size is None:
        return None
    if not isinstance(size, int) or isinstance(size, bool) or size < 1:
        name = getattr(model, "name", type(model).__name__)
        raise SctError(f"model '{name}': max_batch must be a positive integer, not {size!r}")
    return size


def batches(calls: Iterable[Call], max_batch: int) -> list[tuple[Call, ...]]:
    """``calls`` in groups of at most ``max_batch``, by prompt length (ties: the given order),
    so that a batch's prompts need little padding."""
    ordered = sorted(calls, key=lambda call: sum(len(m.get("content") or "") for m in call.messages))
    return [tuple(ordered[i:i + max_batch]) for i in range(0, len(ordered), max_batch)]


@dataclass(frozen=True)
class _Job:
    """What one worker thread does: ``model.chat_batch`` on ``calls`` (``batched``), else
    ``model.chat`` on its one call."""

    calls: tuple[Call, ...]
    batched: bool


def run_calls(model: Any, calls: Iterable[Call], options: dict[str, Any], *, concurrency: int = 4,
              timeout: float | None = None, max_batch: int | None = None) -> Iterator[tuple[Call, Reply]]:
    """Run ``calls`` with at most ``concurrency`` jobs in flight; yield each ``(call, reply)`` as it ends.

    ``max_batch`` (see ``batch_size``): run the calls as ``model.chat_batch`` batches of up to that
    many; ``None``: one ``model.chat`` per call.  A job still running ``timeout`` seconds after it
    started is given up: each of its calls gets a timeout reply.
    """
    if max_batch is None:
        pending = deque(_Job((call,), False) for call in calls)
    else:
        pending = deque(_Job(batch, True) for batch in batches(calls, max_batch))
    done: queue.Queue = queue.Queue()
    running: dict[int, tuple[_Job, float]] = {}
    counter = 0
    while True:
        while pending and len(running) < max(1, concurrency):
            job = pending.popleft()
            counter += 1
            running[counter] = (job, time.monotonic())
            threading.Thread(target=_work, args=(counter, model, job, options, done), daemon=True).start()
        if not running:
            return
        wait = None
        if timeout is not None:
            wait = max(0.0, min(start for _, start in running.values()) + timeout - time.monotonic())
        try:
            job_id, outcome, raised = done.get(timeout=wait)
        except queue.Empty:
            now = time.monotonic()
            for job_id, (job, start) in list(running.items()):
                if now - start >= timeout:
                    del running[job_id]
                    for call in job.calls:
                        yield call, Reply(None, error=f"timeout: no reply within {timeout:g} s", latency_s=now - start)
            continue
        if job_id not in running:  # it was abandoned and its outcome comes too late
            continue
        job, _ = running.pop(job_id)
        if isinstance(outcome, BaseException):
            raise outcome
        if raised and len(job.calls) > 1:  # whose call made the batch fail? each alone
            pending.extendleft(_Job((call,), False) for call in reversed(job.calls))
            continue
        yield from zip(job.calls, outcome)


def _work(job_id: int, model: Any, job: _Job, options: dict[str, Any], done: queue.Queue) -> None:
    """One job on a worker thread.  To ``done``: its replies (one per call) and whether the model
    raised, or the ``BaseException`` that is not an ``Exception`` (a kill) it raised."""
    started = time.perf_counter()
    try:
        if job.batched:
            responses = model.chat_batch([call.messages for call in job.calls], **options)
            if not isinstance(responses, list) or len(responses) != len(job.calls):
                got = f"{len(responses)} replies" if isinstance(responses, list) else f"a {type(responses).__name__}"
                raise SctError(f"chat_batch returned {got} for {len(job.calls)} conversations")
        else:
            responses = [model.chat(job.calls[0].messages, **{**options, **job.calls[0].options})]
        latency = time.perf_counter() - started
        done.put((job_id, [reply_from_response(response, latency) for response in responses], False))
    except Exception as exc:  # any failure of the model (or of reading its response) is a scored outcome
        done.put((job_id, [error_reply(exc, time.perf_counter() - started)] * len(job.calls), True))
    except BaseException as exc:
        done.put((job_id, exc, True))

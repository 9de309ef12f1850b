"""Model calls: many at once, each with a deadline, every outcome a ``Reply`` (never an exception).

Each call is ``model.chat(messages, **options)`` on its own daemon thread, at most
``concurrency`` at once, so a model that blocks (litellm, an HTTP server, a local model behind a
lock) is called concurrently and each reply is logged the moment it arrives.  A call that
raises, returns something that is not a chat completion, or outlives its deadline becomes a
``Reply`` with ``error`` set; the evaluation scores it ``model-error`` and goes on.  A call
past its deadline is abandoned: its thread runs on in the background (a Python thread cannot
be stopped) and whatever it returns later is ignored, so one hung request never holds up the
others; the model's own client timeout, if it has one, ends the request itself.

The models' ``batch`` methods are not used: litellm's fails the whole batch when one call
fails and returns only when the slowest call is done, where one thread per call isolates
failures and lets every record be written (and survive a kill) as soon as it is ready.
"""

from __future__ import annotations

import queue
import threading
import time
from dataclasses import dataclass
from typing import Any, Iterable, Iterator


@dataclass(frozen=True)
class Call:
    """One chat request; ``key`` says what it is for."""

    key: Any
    messages: list[dict]


@dataclass(frozen=True)
class Reply:
    """What came back for one call."""

    content: str | None
    completion_tokens: int | None = None
    prompt_tokens: int | None = None
    finish_reason: str | None = None
    error: str | None = None  # set when the call failed; ``content`` is then ``None``
    latency_s: float = 0.0


def _field(obj: Any, name: str) -> Any:
    """``obj.name`` or ``obj[name]`` (litellm objects, plain dicts), else ``None``."""
    if obj is None:
        return None
    value = getattr(obj, name, None)
    if value is None and isinstance(obj, dict):
        value = obj.get(name)
    return value


def _count(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) and value >= 0 else None


def reply_from_response(response: Any, latency_s: float = 0.0) -> Reply:
    """Read an OpenAI-style chat completion; anything else is a ``Reply`` with an error."""
    choices = _field(response, "choices")
    if not choices:
        return Reply(None, error=f"malformed response (no choices): {str(response)[:200]!r}", latency_s=latency_s)
    choice = choices[0]
    content = _field(_field(choice, "message"), "content")
    if content is not None and not isinstance(content, str):
        return Reply(None, error=f"malformed response (content is {type(content).__name__})", latency_s=latency_s)
    usage = _field(response, "usage")
    return Reply(
        content if content is not None else "",
        completion_tokens=_count(_field(usage, "completion_tokens")),
        prompt_tokens=_count(_field(usage, "prompt_tokens")),
        finish_reason=_field(choice, "finish_reason"),
        latency_s=latency_s,
    )


def error_reply(exc: BaseException, latency_s: float = 0.0) -> Reply:
    message = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return Reply(None, error=f"{type(exc).__name__}: {message}"[:500], latency_s=latency_s)


def run_calls(model: Any, calls: Iterable[Call], options: dict[str, Any], *, concurrency: int = 4,
              timeout: float | None = None) -> Iterator[tuple[Call, Reply]]:
    """Run ``calls`` with at most ``concurrency`` in flight; yield each ``(call, reply)`` as it ends.

    A call still running ``timeout`` seconds after it started is given up with a timeout reply.
    """
    done: queue.Queue = queue.Queue()
    running: dict[int, tuple[Call, float]] = {}
    pending = iter(calls)
    exhausted = False
    counter = 0
    while True:
        while not exhausted and len(running) < max(1, concurrency):
            call = next(pending, None)
            if call is None:
                exhausted = True
                break
            counter += 1
            running[counter] = (call, time.monotonic())
            threading.Thread(target=_call, args=(counter, model, call, options, done), daemon=True).start()
        if not running:
            return
        wait = None
        if timeout is not None:
            wait = max(0.0, min(start for _, start in running.values()) + timeout - time.monotonic())
        try:
            job_id, reply = done.get(timeout=wait)
        except queue.Empty:
            now = time.monotonic()
            for job_id, (call, start) in list(running.items()):
                if now - start >= timeout:
                    del running[job_id]
                    yield call, Reply(None, error=f"timeout: no reply within {timeout:g} s", latency_s=now - start)
            continue
        if job_id in running:  # else it was abandoned and its reply comes too late
            call, _ = running.pop(job_id)
            yield call, reply


def _call(job_id: int, model: Any, call: Call, options: dict[str, Any], done: queue.Queue) -> None:
    """One chat call on a worker thread; its ``Reply`` goes to ``done``."""
    started = time.perf_counter()
    try:
        reply = reply_from_response(model.chat(call.messages, **options), time.perf_counter() - started)
    except Exception as exc:  # any failure of the model (or of reading its response) is a scored outcome
        reply = error_reply(exc, time.perf_counter() - started)
    done.put((job_id, reply))

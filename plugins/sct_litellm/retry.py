"""When and how long to wait before calling a model again."""

from __future__ import annotations

import random
from dataclasses import dataclass
from .runtime import litellm as load_litellm


def retryable_errors() -> tuple[type[BaseException], ...]:
    """litellm's exceptions for failures that may pass: rate limits, server errors, time-outs."""
    litellm = load_litellm()

    return (
        litellm.RateLimitError,
        litellm.InternalServerError,
        litellm.ServiceUnavailableError,
        litellm.BadGatewayError,
        litellm.Timeout,
        litellm.APIConnectionError,
    )


def is_retryable(exc: BaseException) -> bool:
    """Whether ``exc`` is worth another attempt (a litellm transient error, or any 5xx)."""
    litellm = load_litellm()

    if isinstance(exc, retryable_errors()):
        return True
    return isinstance(exc, litellm.APIError) and (getattr(exc, "status_code", 0) or 0) >= 500

_RNG = random.Random()


@dataclass(frozen=True)
class RetryPolicy:
    """Exponential backoff with full jitter: attempt ``k`` (from 1) waits up to
    ``min(max_delay, base_delay * 2**(k-1))`` seconds, or the server's ``Retry-After`` if longer."""

    max_retries: int = 5
    base_delay: float = 0.5
    max_delay: float = 30.0

    def delay(self, attempt: int, exc: BaseException, rng: random.Random | None = None) -> float:
        """Seconds to wait before attempt ``attempt + 1`` after ``exc``."""
        rng = rng or _RNG
        ceiling = min(self.max_delay, self.base_delay * 2 ** (attempt - 1))
        return max(rng.uniform(ceiling / 2, ceiling), min(self.max_delay, _retry_after(exc)))


def _retry_after(exc: BaseException) -> float:
    """The ``Retry-After`` seconds a server sent with ``exc`` (0 when none)."""
    response = getattr(exc, "response", None)
    headers = getattr(response, "headers", None) or {}
    try:
        return max(0.0, float(headers.get("retry-after", 0)))
    except (TypeError, ValueError):
        return 0.0

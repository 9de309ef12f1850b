"""A client of an openpi-protocol policy server (pi0, pi0-FAST, pi0.5 ``serve_policy.py``).

The protocol: a websocket; the server's first frame is its metadata; then each binary frame the
client sends is an observation and each binary frame back is the policy's output (an action
chunk under ``"actions"``); a text frame is the server's error (a traceback), after which it
closes the connection.  Every failure is an ``SctError`` that names the server.
"""

from __future__ import annotations

import time
from typing import Any

from sct_sdk.errors import SctError

from .extra import need
from .wire import pack, unpack


class PolicyError(SctError):
    """The policy server could not be reached, failed, or closed the connection."""


class PolicyClient:
    """One connection to a policy server at ``url`` (``ws://host:port``).

    ``connect_timeout_s``: how long to keep trying while the server starts; ``timeout_s``: the
    longest wait for one reply.  Use as a context manager, or call ``close()``.
    """

    def __init__(self, url: str, *, connect_timeout_s: float = 10.0, timeout_s: float = 30.0,
                 api_key: str | None = None):
        errors = need("websockets.exceptions")
        connect = need("websockets.sync.client").connect
        self.url, self.timeout_s = url, timeout_s
        headers = {"Authorization": f"Api-Key {api_key}"} if api_key else None
        deadline = time.monotonic() + connect_timeout_s
        while True:
            try:
                connection = connect(url, compression=None, max_size=None, open_timeout=connect_timeout_s,
                                     additional_headers=headers)
                self._connection = connection.__enter__()  # held open until close(), as a with block would
                break
            except errors.InvalidURI:
                raise PolicyError(f"policy server URL {url!r} is not a ws:// or wss:// URL") from None
            except (OSError, errors.WebSocketException) as exc:
                if time.monotonic() >= deadline:
                    raise PolicyError(f"cannot reach the policy server at {url}: {exc}") from None
                time.sleep(0.1)
        self.metadata: dict[str, Any] = self._receive("metadata")

    def infer(self, observation: dict[str, Any]) -> dict[str, Any]:
        """Send one observation, return the policy's output (e.g. ``{"actions": array (H, D)}``)."""
        try:
            self._connection.send(pack(observation))
        except need("websockets.exceptions").ConnectionClosed as exc:
            raise self._closed(exc) from None
        return self._receive("the reply to an observation")

    def _receive(self, what: str) -> Any:
        try:
            frame = self._connection.recv(timeout=self.timeout_s)
        except TimeoutError:
            raise PolicyError(f"policy server at {self.url}: nothing within {self.timeout_s:g} s "
                              f"(waiting for {what})") from None
        except need("websockets.exceptions").ConnectionClosed as exc:
            raise self._closed(exc) from None
        if isinstance(frame, str):
            lines = [line for line in frame.strip().splitlines() if line.strip()]
            raise PolicyError(f"policy server at {self.url} failed: {lines[-1] if lines else 'no message'}")
        value = unpack(frame)
        if not isinstance(value, dict):
            raise PolicyError(f"policy server at {self.url}: {what} is a {type(value).__name__}, not a map")
        return value

    def _closed(self, exc: Exception) -> PolicyError:
        received = getattr(exc, "rcvd", None)
        detail = f" (code {received.code}{': ' + received.reason if received.reason else ''})" if received else ""
        return PolicyError(f"policy server at {self.url} closed the connection{detail}")

    def close(self) -> None:
        self._connection.close()

    def __enter__(self) -> PolicyClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

"""Model strings with an optional server address: ``MODEL@http://HOST:PORT/v1``."""

from __future__ import annotations

import re
from urllib.parse import urlsplit

from .check import ModelConfigError

#: what may follow an ``@`` inside a model name: a version (Vertex AI's
#: ``claude-3-5-sonnet@20240620``, ``gemini-1.0-pro@001``, ``codestral@latest``)
_VERSION = re.compile(r"\d[\w-]*|latest")


def split_spec(spec: str) -> tuple[str, str | None]:
    """``(model, api_base)``: the part after the last ``@`` is the server's address unless it is
    a version of the model (digits first, or ``latest``); an address that is no http(s) URL with
    a host is a ``ModelConfigError``."""
    model, sep, tail = spec.rpartition("@")
    if not sep or not model or _VERSION.fullmatch(tail):
        return spec, None
    if not _is_url(tail):
        raise ModelConfigError(f"model '{spec}': the server URL '{tail}' is malformed; write "
                               "MODEL@http://HOST:PORT/v1 (e.g. openai/NAME@http://127.0.0.1:8000/v1)")
    return model, tail


def _is_url(text: str) -> bool:
    try:
        parts = urlsplit(text)
        return parts.scheme in ("http", "https") and bool(parts.hostname) and (parts.port or 0) >= 0
    except ValueError:  # a port that is no number from 0 to 65535
        return False

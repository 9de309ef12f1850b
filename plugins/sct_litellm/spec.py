"""Model strings with an optional server address: ``MODEL@http://HOST:PORT/v1``."""

from __future__ import annotations


def split_spec(spec: str) -> tuple[str, str | None]:
    """``(model, api_base)``: the part after the last ``@`` is an address only when it is a URL
    (``@`` also occurs in model names, e.g. Vertex AI's ``claude-3-5-sonnet@20240620``)."""
    model, sep, tail = spec.rpartition("@")
    if sep and tail.startswith(("http://", "https://")):
        return model, tail
    return spec, None

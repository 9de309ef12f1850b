"""Checks of a model string before any work starts, each failing with one line saying what to fix."""

from __future__ import annotations

import json
import os
import urllib.error
import urllib.request

from sct_sdk.errors import SctError
from .runtime import litellm as load_litellm

PROVIDERS_DOC = "https://docs.litellm.ai/docs/providers"


class ModelConfigError(SctError):
    """A model string, credential or server address that cannot work."""


def resolve_provider(spec: str, api_base: str | None) -> tuple[str, str, str | None]:
    """``(model, provider, api_base)`` as litellm routes ``spec``, or a ``ModelConfigError``."""
    litellm = load_litellm()

    try:
        model, provider, _key, dynamic_base = litellm.get_llm_provider(model=spec, api_base=api_base)
    except Exception:  # litellm raises BadRequestError (and others) for strings it cannot route
        raise ModelConfigError(
            f"model '{spec}': litellm cannot tell which provider serves it; write PROVIDER/MODEL, "
            f"e.g. openai/gpt-4o-mini, anthropic/claude-3-5-haiku-latest, ollama/llama3 ({PROVIDERS_DOC})"
        ) from None
    return model, provider, api_base or dynamic_base or os.environ.get(f"{provider.upper()}_API_BASE")


def missing_keys(spec: str, api_key: str | None, api_base: str | None) -> list[str]:
    """The environment variables (API keys, ...) the provider of ``spec`` needs and lacks."""
    litellm = load_litellm()

    return list(litellm.validate_environment(model=spec, api_key=api_key, api_base=api_base).get("missing_keys") or [])


def check_credentials(spec: str, api_key: str | None, api_base: str | None) -> None:
    """Fail when the provider needs environment variables that are not set."""
    missing = missing_keys(spec, api_key, api_base)
    if missing:
        names = " and ".join(missing)
        raise ModelConfigError(f"model '{spec}': set {names} in the environment (or pass api_key=... / api_base=...)")


def check_reachable(spec: str, api_base: str, timeout: float = 5.0) -> list[dict]:
    """Fail when nothing answers HTTP at ``api_base`` (any HTTP status counts as an answer);
    returns the server's model list (``GET /models``), empty when it sent none."""
    url = api_base.rstrip("/") + "/models"
    try:
        with urllib.request.urlopen(urllib.request.Request(url, method="GET"), timeout=timeout) as response:
            body = response.read()
    except urllib.error.HTTPError:
        return []  # the server answered (401, 404, ...): it is there
    except (urllib.error.URLError, OSError, ValueError) as exc:
        reason = getattr(exc, "reason", exc)
        raise ModelConfigError(
            f"model '{spec}': cannot reach the server at {api_base} ({reason}); start it "
            "(e.g. `sct serve MODEL_DIR --port PORT`) or fix api_base"
        ) from None
    try:
        listed = json.loads(body).get("data")
    except (ValueError, AttributeError):
        return []
    return [m for m in listed if isinstance(m, dict)] if isinstance(listed, list) else []


def check_model(spec: str, *, api_key: str | None = None, api_base: str | None = None, timeout: float = 5.0) -> dict:
    """Run every check on ``spec``; returns what was found (``model``, ``provider``, ``api_base``,
    and the ``prompt_style`` an sct server lists for the model, else ``None``).

    The server is probed only when an ``api_base`` is known (given, or a local provider's
    default such as Ollama's); hosted APIs at their default address are not called.  With an
    explicit ``api_base`` (a self-hosted server) no API key is required.
    """
    model, provider, base = resolve_provider(spec, api_base)
    if api_base is None:
        check_credentials(spec, api_key, base)
    listed = check_reachable(spec, base, timeout) if base else []
    style = next((m.get("prompt_style") for m in listed if m.get("id") == model), None)
    return {"model": model, "provider": provider, "api_base": base, "prompt_style": style}

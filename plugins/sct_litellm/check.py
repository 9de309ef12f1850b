"""Checks of a model string before any work starts, each failing with one line saying what to fix."""

from __future__ import annotations

import json
import os
import urllib.error
import urllib.request
from pathlib import Path

from sct_sdk.errors import SctError
from .runtime import litellm as load_litellm

PROVIDERS_DOC = "https://docs.litellm.ai/docs/providers"


class ModelConfigError(SctError):
    """A model string, credential or server address that cannot work."""


#: the field of a ``GET /models`` entry giving the model's context, by server (vLLM, others)
CONTEXT_FIELDS = ("max_model_len", "context_length", "context_window")


def check_not_a_path(spec: str) -> None:
    """Fail when ``spec`` names a file or folder (one that exists, or is written as a path) rather
    than a model string: a model directory would have been claimed by the hf plugin."""
    path = Path(spec).expanduser()
    if not (path.exists() or spec.startswith(("/", "./", "../", "~")) or spec.endswith("/")):
        return
    if (path / "config.json").is_file():
        why = "it holds config.json, but no plugin loads model directories (install sct[hf])"
    elif path.is_dir():
        why = "the folder holds no config.json"
    else:
        why = "it is a file" if path.exists() else "no such folder"
    raise ModelConfigError(f"model '{spec}': no model directory at {path} ({why})")


def resolve_provider(spec: str, api_base: str | None) -> tuple[str, str, str | None]:
    """``(model, provider, api_base)`` as litellm routes ``spec``, or a ``ModelConfigError``."""
    litellm = load_litellm()

    check_not_a_path(spec)
    try:
        model, provider, _key, dynamic_base = litellm.get_llm_provider(model=spec, api_base=api_base)
    except Exception:  # litellm raises BadRequestError (and others) for strings it cannot route
        folder = f"no model directory at {spec}, and " if "/" in spec or os.sep in spec else ""
        raise ModelConfigError(
            f"model '{spec}': {folder}litellm cannot tell which provider serves it; write PROVIDER/MODEL, "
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


def served_entry(spec: str, model: str, api_base: str, listed: list[dict]) -> dict:
    """The server's entry for ``model`` in its model list (``{}`` when it lists none); a model
    it does not list is a ``ModelConfigError`` naming those it serves."""
    if not listed:
        return {}
    for entry in listed:
        if entry.get("id") in (model, f"{model}:latest"):  # Ollama lists its default tag
            return entry
    served = ", ".join(f"'{m.get('id')}'" for m in listed[:10]) + (", ..." if len(listed) > 10 else "")
    raise ModelConfigError(f"model '{spec}': the server at {api_base} does not serve '{model}'; it serves {served}")


def context_length(entry: dict) -> int | None:
    """The context (prompt and reply, in tokens) a model list entry gives, if any."""
    value = next((entry[name] for name in CONTEXT_FIELDS if name in entry), None)
    return value if isinstance(value, int) and not isinstance(value, bool) and value > 0 else None


def check_model(spec: str, *, api_key: str | None = None, api_base: str | None = None, timeout: float = 5.0) -> dict:
    """Run every check on ``spec``; returns what was found (``model``, ``provider``, ``api_base``,
    the ``prompt_style`` an sct server lists for the model, else ``None``, and the
    ``context_length`` the server lists, else ``None``).

    The server is probed only when an ``api_base`` is known (given, or a local provider's
    default such as Ollama's); hosted APIs at their default address are not called.  With an
    explicit ``api_base`` (a self-hosted server) no API key is required.  A server that lists
    its models (``GET /models``, as OpenAI-compatible servers and ``sct serve`` do) must list
    this one.
    """
    model, provider, base = resolve_provider(spec, api_base)
    if api_base is None:
        check_credentials(spec, api_key, base)
    entry = served_entry(spec, model, base, check_reachable(spec, base, timeout)) if base else {}
    return {"model": model, "provider": provider, "api_base": base, "prompt_style": entry.get("prompt_style"),
            "context_length": context_length(entry)}

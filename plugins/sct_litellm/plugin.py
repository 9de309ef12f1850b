"""Hook implementations of the sct_litellm plugin: any model string through litellm.

Environment: ``SCT_LLM_CACHE`` (a directory) turns on the response cache for models
resolved from strings; ``SCT_LLM_USAGE_LOG`` (a JSONL file) records every call.
"""

from __future__ import annotations

import os

from sct_sdk import hookimpl
from sct_sdk.lazycli import lazy_command


@hookimpl(trylast=True)
def sct_resolve_model(spec):
    """Claim every string (after the other plugins), checked before it is handed out."""
    from .model import LiteLLMModel
    from .spec import split_spec

    model, api_base = split_spec(spec)
    resolved = LiteLLMModel(
        model,
        api_base=api_base,
        cache_dir=os.environ.get("SCT_LLM_CACHE") or None,
        usage_log=os.environ.get("SCT_LLM_USAGE_LOG") or None,
    )
    resolved.check()
    return resolved


@hookimpl
def sct_register_commands(cli):
    cli.add_command(lazy_command(
        "models", "sct_litellm.cli:models_group",
        "Language models: any litellm model string, or a local model directory."))

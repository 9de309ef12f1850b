"""sct_litellm: any language model through litellm (hosted APIs, OpenAI-compatible servers).

``import sct_litellm`` does not import litellm; the first call does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "ModelConfigError": "check",
    "check_model": "check",
    "LiteLLMModel": "model",
    "ModelCallError": "model",
    "RetryPolicy": "retry",
    "CallUsage": "usage",
    "UsageLog": "usage",
}

if TYPE_CHECKING:
    from .check import ModelConfigError, check_model
    from .model import LiteLLMModel, ModelCallError
    from .retry import RetryPolicy
    from .usage import CallUsage, UsageLog

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["CallUsage", "LiteLLMModel", "ModelCallError", "ModelConfigError", "RetryPolicy", "UsageLog", "check_model"]

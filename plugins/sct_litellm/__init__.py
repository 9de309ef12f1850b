"""sct_litellm: any language model through litellm (hosted APIs, OpenAI-compatible servers).

``import sct_litellm`` does not import litellm; the first call does.
"""

from .check import ModelConfigError, check_model
from .model import LiteLLMModel, ModelCallError
from .retry import RetryPolicy
from .usage import CallUsage, UsageLog

__all__ = ["CallUsage", "LiteLLMModel", "ModelCallError", "ModelConfigError", "RetryPolicy", "UsageLog", "check_model"]

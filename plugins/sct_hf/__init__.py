"""sct_hf: local Hugging Face models in-process, the tiny-model builder, and ``sct serve``.

``HFModel`` (a ``LanguageModel``), ``build_tiny_model``, ``train_tokenizer`` and
``conversation_texts`` (what a tokenizer for chats with tools trains on); importing
this package does not import torch or transformers.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "ChatRequestError": "local",
    "HFModel": "local",
    "is_model_dir": "local",
    "build_tiny_model": "tiny",
    "conversation_texts": "tiny",
    "train_tokenizer": "tiny",
}

if TYPE_CHECKING:
    from .local import ChatRequestError, HFModel, is_model_dir
    from .tiny import build_tiny_model, conversation_texts, train_tokenizer

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["ChatRequestError", "HFModel", "build_tiny_model", "conversation_texts", "is_model_dir", "train_tokenizer"]

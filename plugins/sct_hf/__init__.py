"""sct_hf: local Hugging Face models in-process, the tiny-model builder, and ``sct serve``.

``HFModel`` (a ``LanguageModel``), ``build_tiny_model``, ``train_tokenizer`` and
``conversation_texts`` (what a tokenizer for chats with tools trains on); importing
this package does not import torch or transformers.
"""

from .local import ChatRequestError, HFModel, is_model_dir
from .tiny import build_tiny_model, conversation_texts, train_tokenizer

__all__ = ["ChatRequestError", "HFModel", "build_tiny_model", "conversation_texts", "is_model_dir", "train_tokenizer"]

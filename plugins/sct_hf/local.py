"""``HFModel``: a local Hugging Face model directory as a ``LanguageModel``, run in-process.

The prompt is the tokenizer's chat template applied to OpenAI-style messages (with ``tools``
when given); replies come back as OpenAI chat completions with token usage, tool calls read
from ``<tool_call>`` blocks.  torch and transformers are imported on first use.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from sct_sdk.errors import SctError
from sct_sdk.prompts import recorded_prompt_style

from .completion import OpenAIObject, chat_completion
from .messages import ChatRequestError, template_messages
from .toolcalls import parse_tool_calls

#: reply length when a request names none (less if the context is shorter)
DEFAULT_MAX_TOKENS = 256


def is_model_dir(path: str | Path) -> bool:
    """Whether ``path`` is a Hugging Face model directory (holds ``config.json``)."""
    return (Path(path) / "config.json").is_file()


class HFModel:
    """A causal LM loaded from ``path`` with ``AutoModelForCausalLM`` and its tokenizer.

    ``device``: ``"cpu"``, ``"cuda"``, ... (default: CUDA when available); ``dtype``: a torch
    dtype name or ``"auto"`` (the checkpoint's).  Generation is serialised by a lock, so one
    instance may be shared by threads (the HTTP server does).  ``sct eval`` sends the tasks
    through ``chat_batch``, up to ``max_batch`` at a time (set it on the instance to change it).
    """

    #: callers that run requests in parallel (``sct eval``) gain nothing past one at a time
    max_concurrency = 1
    #: most conversations ``sct eval`` puts in one ``chat_batch`` (one ``generate``); a batch
    #: that fails, out of memory for one, is run again one conversation at a time
    max_batch = 32

    def __init__(self, path: str | Path, *, name: str | None = None, device: str | None = None, dtype: str = "auto"):
        self.path = Path(path)
        if not is_model_dir(self.path):
            raise SctError(f"{self.path}: not a Hugging Face model directory (no config.json there)")
        self.name = name or self.path.resolve().name
        self._device = device
        self._dtype = dtype
        self._lock = threading.Lock()
        self._loaded: tuple[Any, Any] | None = None
        #: the prompt style recorded in the directory (how the model was trained), or ``None``
        self.prompt_style = recorded_prompt_style(self.path)

    def _load(self) -> tuple[Any, Any]:
        if self._loaded is None:
            import torch
            from transformers import AutoModelForCausalLM, AutoTokenizer

            device = self._device or ("cuda" if torch.cuda.is_available() else "cpu")
            tokenizer = AutoTokenizer.from_pretrained(self.path)
            if tokenizer.chat_template is None:
                raise SctError(f"{self.path}: the tokenizer has no chat template")
            if tokenizer.pad_token is None:  # many checkpoints have none; batches need one
                tokenizer.pad_token = tokenizer.eos_token
            dtype = self._dtype if self._dtype == "auto" else getattr(torch, self._dtype)
            with _no_loading_bar():  # sct reports its own progress; the caller's setting is restored
                model = AutoModelForCausalLM.from_pretrained(self.path, dtype=dtype).to(device).eval()
            self._loaded = (tokenizer, model)
        return self._loaded

    def check(self) -> dict[str, Any]:
        """Read the config and tokenizer (not the weights); fail with one line if unusable."""
        from transformers import AutoConfig, AutoTokenizer

        try:
            config = AutoConfig.from_pretrained(self.path)
            tokenizer = AutoTokenizer.from_pretrained(self.path)
        except (OSError, ValueError) as exc:
            raise SctError(f"{self.path}: cannot load the model: {str(exc).splitlines()[0]}") from None
        if tokenizer.chat_template is None:
            raise SctError(f"{self.path}: the tokenizer has no chat template")
        return {"path": str(self.path), "model_type": config.model_type, "name": self.name}

    def load(self) -> "HFModel":
        """Load the weights now (otherwise the first ``chat`` does)."""
        with self._lock:
            self._load()
        return self

    @property
    def context_length(self) -> int:
        return int(getattr(self._load()[1].config, "max_position_embeddings", 0) or 0)

    def prompt(self, messages: list[dict[str, Any]], tools: list[dict[str, Any]] | None = None) -> str:
        """The text the model sees for ``messages``: its chat template with the generation prompt."""
        from jinja2 import TemplateError

        tokenizer, _ = self._load()
        try:
            return tokenizer.apply_chat_template(
                template_messages(messages), tools=tools or None, tokenize=False, add_generation_prompt=True
            )
        except TemplateError as exc:  # templates raise on conversations they refuse (roles out of order, ...)
            raise ChatRequestError(f"the chat template refuses these messages: {exc}") from None

    def chat(self, messages: list[dict[str, Any]], **options: Any) -> OpenAIObject:
        """Generate ``n`` replies to ``messages``.

        Options (OpenAI names): ``max_tokens`` / ``max_completion_tokens``, ``temperature``
        (0: greedy; unset: the model's generation config), ``top_p``, ``n``, ``stop``, ``seed``,
        ``tools``, ``tool_choice`` (``"none"`` hides the tools).  Others are ignored.
        """
        return self.chat_batch([messages], **options)[0]

    def chat_batch(self, conversations: list[list[dict[str, Any]]], **options: Any) -> list[OpenAIObject]:
        """Replies to several conversations that share ``options``, generated as one left-padded
        batch (what the server does with requests that arrive together)."""
        if not conversations:
            raise ChatRequestError("no conversations given")
        tools = options.get("tools") if options.get("tool_choice") != "none" else None
        request = _GenerationRequest.from_options(options)
        with self._lock:
            tokenizer, model = self._load()
            texts = [self.prompt(messages, tools) for messages in conversations]
            outputs, prompt_tokens = self._generate(tokenizer, model, texts, request)
        replies = []
        for row, prompt_length in enumerate(prompt_tokens):
            choices, completion_tokens = [], 0
            for index, ids in enumerate(outputs[row * request.n:(row + 1) * request.n]):
                choice, used = _choice(tokenizer, index, ids, request.stop, parse_tools=bool(tools))
                choices.append(choice)
                completion_tokens += used
            replies.append(chat_completion(self.name, choices, prompt_length, completion_tokens))
        return replies

    def _generate(self, tokenizer: Any, model: Any, texts: list[str],
                  request: "_GenerationRequest") -> tuple[list[list[int]], list[int]]:
        """Generated ids of every row (``n`` rows per text) and the prompt length of every text."""
        import torch

        inputs = tokenizer(texts, return_tensors="pt", add_special_tokens=False, padding=True,
                           padding_side="left").to(model.device)
        prompt_tokens = [int(n) for n in inputs["attention_mask"].sum(dim=1)]
        longest, limit = max(prompt_tokens), self.context_length
        max_new_tokens = request.max_tokens
        if max_new_tokens is None:  # unset: the default, as far as the context allows
            max_new_tokens = min(DEFAULT_MAX_TOKENS, limit - longest) if limit else DEFAULT_MAX_TOKENS
        if limit and (max_new_tokens < 1 or longest + max_new_tokens > limit):
            raise ChatRequestError(
                f"the prompt has {longest} tokens and max_tokens is {max_new_tokens}: "
                f"more than the model's context of {limit} tokens"
            )
        if request.seed is not None:
            torch.manual_seed(request.seed)
        kwargs = request.generate_kwargs(max_new_tokens, model.generation_config)
        with torch.no_grad():
            output = model.generate(
                **inputs,
                **kwargs,
                pad_token_id=tokenizer.pad_token_id,
                eos_token_id=tokenizer.eos_token_id,
            )
        width = inputs["input_ids"].shape[1]
        copies = request.n // kwargs["num_return_sequences"]  # greedy: n identical replies
        return [row[width:].tolist() for row in output for _ in range(copies)], prompt_tokens


@contextmanager
def _no_loading_bar() -> Iterator[None]:
    """transformers' progress bars off for the duration (its "Loading weights" bar on stderr)."""
    from transformers.utils import logging

    enabled = logging.is_progress_bar_enabled()
    logging.disable_progress_bar()
    try:
        yield
    finally:
        if enabled:
            logging.enable_progress_bar()


class _GenerationRequest:
    """The generation options of one chat request, checked."""

    def __init__(self, max_tokens: int | None, n: int, temperature: float | None, top_p: float | None,
                 stop: list[str], seed: int | None):
        self.max_tokens, self.n, self.temperature, self.top_p = max_tokens, n, temperature, top_p
        self.stop, self.seed = stop, seed

    @classmethod
    def from_options(cls, options: dict[str, Any]) -> "_GenerationRequest":
        max_tokens = _first_set(options, "max_completion_tokens", "max_tokens")
        n = _first_set(options, "n", default=1)
        temperature, top_p = options.get("temperature"), options.get("top_p")
        stop = options.get("stop") or []
        stop = [stop] if isinstance(stop, str) else list(stop)
        if max_tokens is not None and (not isinstance(max_tokens, int) or max_tokens < 1):
            raise ChatRequestError(f"max_tokens must be a positive integer, got {max_tokens!r}")
        if not isinstance(n, int) or n < 1:
            raise ChatRequestError(f"n must be a positive integer, got {n!r}")
        if temperature is not None and not (isinstance(temperature, (int, float)) and temperature >= 0):
            raise ChatRequestError(f"temperature must be a number >= 0, got {temperature!r}")
        if top_p is not None and not (isinstance(top_p, (int, float)) and 0 < top_p <= 1):
            raise ChatRequestError(f"top_p must be in (0, 1], got {top_p!r}")
        if options.get("stream"):
            raise ChatRequestError("streaming is not supported: send stream=false")
        return cls(max_tokens, n, temperature, top_p, stop, options.get("seed"))

    def generate_kwargs(self, max_new_tokens: int, defaults: Any) -> dict[str, Any]:
        """Keyword arguments of ``generate``; ``defaults`` is the model's generation config.
        Greedy decoding draws one sequence per prompt (the caller copies it ``n`` times)."""
        kwargs: dict[str, Any] = {"max_new_tokens": max_new_tokens}
        if self.temperature == 0:
            kwargs["do_sample"] = False
        elif self.temperature is not None or self.top_p is not None:
            kwargs["do_sample"] = True
            if self.temperature is not None:
                kwargs["temperature"] = float(self.temperature)
            if self.top_p is not None:
                kwargs["top_p"] = float(self.top_p)
        sampling = kwargs.get("do_sample", bool(getattr(defaults, "do_sample", False)))
        kwargs["num_return_sequences"] = self.n if sampling else 1
        return kwargs


def _first_set(options: dict[str, Any], *names: str, default: Any = None) -> Any:
    """The value of the first of ``names`` present and not ``None`` in ``options``."""
    return next((options[name] for name in names if options.get(name) is not None), default)


def _choice(tokenizer: Any, index: int, ids: list[int], stop: list[str], parse_tools: bool) -> tuple[dict, int]:
    """One OpenAI choice from generated token ids, and how many tokens it used."""
    eos = tokenizer.eos_token_id
    ended = eos in ids
    if ended:
        ids = ids[: ids.index(eos) + 1]
    text = tokenizer.decode(ids, skip_special_tokens=True)
    cut = min((i for i in (text.find(s) for s in stop) if i >= 0), default=-1)
    if cut >= 0:
        text, ended = text[:cut], True
    message: dict[str, Any] = {"role": "assistant", "content": text}
    finish = "stop" if ended else "length"
    if parse_tools:
        content, calls = parse_tool_calls(text)
        if calls:
            message = {"role": "assistant", "content": content or None, "tool_calls": calls}
            finish = "tool_calls"
    return {"index": index, "message": message, "finish_reason": finish}, len(ids)

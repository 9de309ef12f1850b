"""``HFModel``: a local Hugging Face model directory as a ``LanguageModel``, run in-process.

The prompt is the tokenizer's chat template applied to OpenAI-style messages (with ``tools``
when given); replies come back as OpenAI chat completions with token usage, tool calls read
from ``<tool_call>`` blocks.  torch and transformers are imported on first use.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.prompts import recorded_prompt_style

from .completion import OpenAIObject, chat_completion
from .messages import ChatRequestError, template_messages
from .stopping import TOOL_CALL_OPEN, Listener, Row, RowStops
from .toolcalls import parse_tool_calls

if TYPE_CHECKING:
    from .schema import ChatOptions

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
            #: the most characters one token stands for: a prompt longer than this many times the
            #: context is too long for it, whatever its tokens
            self._longest_token = max(1, max(map(len, tokenizer.get_vocab()), default=1))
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

    def _parts(self) -> tuple[Any, Any]:
        """The tokenizer and model, loaded (under the lock) on first use."""
        if self._loaded is None:
            with self._lock:
                self._load()
        assert self._loaded is not None
        return self._loaded

    @property
    def context_length(self) -> int:
        return int(getattr(self._parts()[1].config, "max_position_embeddings", 0) or 0)

    def prompt(self, messages: list[dict[str, Any]], tools: list[dict[str, Any]] | None = None) -> str:
        """The text the model sees for ``messages``: its chat template with the generation prompt."""
        from jinja2 import TemplateError

        tokenizer, _ = self._parts()
        try:
            return tokenizer.apply_chat_template(
                template_messages(messages), tools=tools or None, tokenize=False, add_generation_prompt=True
            )
        except TemplateError as exc:  # templates raise on conversations they refuse (roles out of order, ...)
            raise ChatRequestError(f"the chat template refuses these messages: {exc}") from None

    def chat(self, messages: list[dict[str, Any]], **options: Any) -> OpenAIObject:
        """Generate ``n`` replies to ``messages``.

        Options (OpenAI names, checked by ``schema.ChatOptions``): ``max_tokens`` /
        ``max_completion_tokens``, ``temperature`` (0: greedy; unset: the model's generation
        config), ``top_p``, ``n``, ``stop``, ``seed``, ``tools``, ``tool_choice`` (``"none"``
        hides the tools, ``"required"`` or a named function starts the reply with a tool
        call), ``logprobs`` / ``top_logprobs``.  Others are ignored.
        """
        return self.chat_batch([messages], **options)[0]

    def chat_batch(self, conversations: list[list[dict[str, Any]]], **options: Any) -> list[OpenAIObject]:
        """Replies to several conversations that share ``options``, generated as one left-padded
        batch (what the server does with requests that arrive together)."""
        if not conversations:
            raise ChatRequestError("no conversations given")
        return self.generate_batch([self.encode(messages, **options) for messages in conversations], **options)

    def encode(self, messages: list[dict[str, Any]], **options: Any) -> Prompt:
        """``messages`` as the token ids the model reads, checked against its context.  Needs no
        lock: the server encodes requests while the model generates others.  A prompt far longer
        than the context is refused by its length in characters, before it is tokenised."""
        request = _GenerationRequest.from_options(options)
        tokenizer, _ = self._parts()
        text = self.prompt(messages, request.tools)
        prefix = self._tool_call_opening(request.tool_choice, request.tools) if request.forces_tool_call else ""
        limit = self.context_length
        if limit and len(text) >= limit * self._longest_token:
            raise ChatRequestError(
                f"the prompt has {len(text)} characters, so at least {len(text) // self._longest_token} tokens: "
                f"more than the model's context of {limit} tokens", param="messages", code="context_length_exceeded")
        ids = tokenizer(text + prefix, add_special_tokens=False)["input_ids"]
        forced = len(tokenizer(prefix, add_special_tokens=False)["input_ids"]) if prefix else 0
        length = len(ids) - forced
        if request.max_tokens is not None and forced >= request.max_tokens:
            raise ChatRequestError(f"max_tokens: {request.max_tokens} leaves no room after the tool call's opening "
                                   f"that tool_choice forces ({forced} tokens)", param="max_tokens")
        if limit and request.max_tokens is not None and len(ids) + request.max_tokens > limit + forced:
            raise ChatRequestError(f"the prompt has {length} tokens and max_tokens is {request.max_tokens}: "
                                   f"more than the model's context of {limit} tokens", param="max_tokens",
                                   code="context_length_exceeded")
        if limit and len(ids) >= limit:
            raise ChatRequestError(f"the prompt has {length} tokens: more than the model's context of {limit} tokens "
                                   f"less one for the reply", param="messages",
                                   code="context_length_exceeded")
        budget = request.max_tokens - forced if request.max_tokens is not None else DEFAULT_MAX_TOKENS
        if limit:
            budget = min(budget, limit - len(ids))
        return Prompt(ids, max(budget, 1), prefix, forced)

    def generate_batch(self, prompts: list[Prompt], listeners: list[Listener] | None = None,
                       **options: Any) -> list[OpenAIObject]:
        """Replies to encoded ``prompts`` (``encode``) that share ``options``, as one batch;
        ``listeners`` (one per prompt) stream their text and cancel their rows."""
        request = _GenerationRequest.from_options(options)
        tokenizer, model = self._parts()
        listeners = listeners or [Listener() for _ in prompts]
        with self._lock:
            rows, logits = self._generate(tokenizer, model, prompts, request, listeners)
        replies, per_prompt = [], len(rows) // len(prompts)
        for number, prompt in enumerate(prompts):
            choices, completion_tokens = [], 0
            for row_number in range(number * per_prompt, (number + 1) * per_prompt):
                row = rows[row_number]
                logprobs = _logprobs(tokenizer, logits, row_number, row.ids, request.top_logprobs) if logits else None
                for index in row.choices:
                    choice, used = _choice(tokenizer, index, row.ids, request.stop, parse_tools=bool(request.tools),
                                           prefix=prompt.prefix, logprobs=logprobs)
                    choices.append(choice)
                    completion_tokens += used + prompt.forced
            replies.append(chat_completion(self.name, choices, len(prompt.ids) - prompt.forced, completion_tokens))
        return replies

    def _generate(self, tokenizer: Any, model: Any, prompts: list[Prompt], request: "_GenerationRequest",
                  listeners: list[Listener]) -> tuple[list[Row], tuple | None]:
        """The rows generated for ``prompts`` (one per prompt, or ``n`` when sampling), each
        ended by ``RowStops``; with logprobs asked for, the raw logits of every step."""
        import torch

        width = max(len(p.ids) for p in prompts)
        pad = tokenizer.pad_token_id
        ids = torch.tensor([[pad] * (width - len(p.ids)) + p.ids for p in prompts], device=model.device)
        mask = torch.tensor([[0] * (width - len(p.ids)) + [1] * len(p.ids) for p in prompts], device=model.device)
        if request.seed is not None:
            torch.manual_seed(request.seed)
        kwargs = request.generate_kwargs(max(p.budget for p in prompts), model.generation_config)
        sampled = kwargs["num_return_sequences"]
        hold = (TOOL_CALL_OPEN,) if request.tools else ()
        rows = [Row(prompt.budget, request.stop, listener, range(k, k + 1) if sampled > 1 else range(request.n),
                    prompt.prefix, hold)
                for prompt, listener in zip(prompts, listeners) for k in range(sampled)]
        with torch.no_grad():
            output = model.generate(
                input_ids=ids,
                attention_mask=mask,
                **kwargs,
                stopping_criteria=[RowStops(rows, tokenizer.eos_token_id, tokenizer)],
                pad_token_id=pad,
                eos_token_id=tokenizer.eos_token_id,
                return_dict_in_generate=True,
                output_logits=request.logprobs,
            )
        return rows, output.logits if request.logprobs else None

    def _tool_call_opening(self, choice: Any, tools: list[dict[str, Any]]) -> str:
        """How the chat template begins a tool call: up to the function's name, or for a named
        ``choice`` through the name up to its arguments; the reply is made to start with it."""
        probe = "sct_tool_name_probe"
        call = {"id": "call_probe", "type": "function", "function": {"name": probe, "arguments": {}}}
        probe_messages = [{"role": "user", "content": "x"}, {"role": "assistant", "content": "", "tool_calls": [call]}]
        text = self._parts()[0].apply_chat_template(template_messages(probe_messages), tools=tools, tokenize=False)
        at = text.find(probe)
        start = text.rfind(TOOL_CALL_OPEN, 0, max(at, 0))
        if start < 0 or at < 0:
            raise ChatRequestError(f"tool_choice: the model's chat template writes no {TOOL_CALL_OPEN} blocks, so "
                                   f"this server cannot make it call a tool; send tool_choice='auto'",
                                   param="tool_choice")
        if not isinstance(choice, dict):
            return text[start:at]
        after = at + len(probe)
        arguments = text.find("{}", after)
        return text[start:at] + choice["function"]["name"] + (text[after:arguments] if arguments >= 0 else "")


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


@dataclass(frozen=True)
class Prompt:
    """One conversation encoded for generation: its token ids, the most tokens its reply may
    take, and the ``prefix`` text forced into the prompt as the reply's start (``forced``
    tokens, counted in the reply: a required tool call's opening)."""

    ids: list[int]
    budget: int
    prefix: str = ""
    forced: int = 0


class _GenerationRequest:
    """The generation options of one chat request, checked (``schema.check_options``)."""

    def __init__(self, options: "ChatOptions"):
        self.max_tokens = options.max_completion_tokens or options.max_tokens
        self.n = options.n or 1
        self.temperature, self.top_p, self.seed = options.temperature, options.top_p, options.seed
        self.stop = [options.stop] if isinstance(options.stop, str) else list(options.stop or [])
        self.tool_choice = options.tool_choice
        self.tools = options.tools if options.tool_choice != "none" else None
        self.forces_tool_call = bool(self.tools) and options.tool_choice not in (None, "auto")
        self.logprobs = bool(options.logprobs)
        self.top_logprobs = options.top_logprobs or 0

    @classmethod
    def from_options(cls, options: dict[str, Any]) -> "_GenerationRequest":
        if options.get("stream"):
            raise ChatRequestError("HFModel does not stream: send stream=false (sct serve streams)", param="stream")
        from .schema import check_options

        return cls(check_options(options))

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


def _choice(tokenizer: Any, index: int, ids: list[int], stop: list[str], parse_tools: bool, prefix: str = "",
            logprobs: list[dict[str, Any]] | None = None) -> tuple[dict, int]:
    """One OpenAI choice from generated token ids (after the forced ``prefix`` text), and how
    many tokens it used: through the end of text or the token that completed a stop string."""
    eos = tokenizer.eos_token_id
    ended = eos in ids
    if ended:
        ids = ids[: ids.index(eos) + 1]
    text = prefix + tokenizer.decode(ids, skip_special_tokens=True)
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
    choice = {"index": index, "message": message, "finish_reason": finish}
    if logprobs is not None:
        choice["logprobs"] = {"content": logprobs[: len(ids)], "refusal": None}
    return choice, len(ids)


def _logprobs(tokenizer: Any, logits: tuple, row: int, ids: list[int], top: int) -> list[dict[str, Any]]:
    """OpenAI's ``logprobs.content`` for the generated ``ids`` of ``row``: each token's
    log-probability under the model (its raw logits) and the ``top`` likeliest at that step."""
    import torch

    def entry(token_id: int, logprob: float) -> dict[str, Any]:
        token = tokenizer.decode([token_id])
        return {"token": token, "logprob": logprob, "bytes": list(token.encode())}

    out = []
    for step, token_id in enumerate(ids):
        scores = torch.log_softmax(logits[step][row].float(), dim=-1)
        best = torch.topk(scores, top) if top else None
        item = entry(token_id, float(scores[token_id]))
        item["top_logprobs"] = [entry(int(i), float(v)) for v, i in zip(best.values, best.indices)] if best else []
        out.append(item)
    return out

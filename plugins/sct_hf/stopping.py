"""Each sequence of a batched ``generate`` ends on its own: at the end of text, a stop string,
its own token budget, or when its request is abandoned; and streams its text as it grows."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field
from typing import Any, Callable

#: a tool call's opening: streamed text stops before it (the call comes whole at the end)
TOOL_CALL_OPEN = "<tool_call>"


@dataclass
class Listener:
    """The caller's side of one conversation in a batch: ``cancelled`` is set when its client
    went away; ``on_text(choice_index, delta)`` receives its replies' text as it is generated
    (called from the generating thread)."""

    cancelled: threading.Event = field(default_factory=threading.Event)
    on_text: Callable[[int, str], None] | None = None


@dataclass
class Row:
    """One sequence of the batch: its budget, its stop strings and who listens to it.

    ``choices`` are the reply indices it stands for (greedy decoding generates one row and
    copies it ``n`` times); ``prefix`` is text the reply starts with that was forced into the
    prompt (a required tool call's opening)."""

    budget: int
    stop: list[str]
    listener: Listener
    choices: range
    prefix: str = ""
    hold: tuple[str, ...] = ()
    ids: list[int] = field(default_factory=list)
    reason: str | None = None  # "stop", "length" or "cancelled" once the row ended
    sent: int = 0

    def step(self, token: int, eos: int | None, decode: Callable[[list[int]], str]) -> bool:
        """Take the row's newest generated ``token``; whether the row has ended."""
        self.ids.append(token)
        if self.listener.cancelled.is_set():
            self.reason = "cancelled"
        elif token == eos:
            self.reason = "stop"
        elif self.stop:  # a stop string ends in the last tokens: as many as it has characters, and a few
            window = decode(self.ids[-(max(map(len, self.stop)) + 4):])
            if any(s in window for s in self.stop):
                self.reason = "stop"
        if self.listener.on_text is not None:
            self._stream(self.prefix + decode(self.ids))
        if self.reason is None and len(self.ids) >= self.budget:
            self.reason = "length"
        return self.reason is not None

    def _stream(self, text: str) -> None:
        """Send the text not sent yet, less what may be the start of a stop string or tool call."""
        assert self.listener.on_text is not None
        end = min([i for i in (text.find(s) for s in (*self.stop, *self.hold)) if i >= 0], default=len(text))
        if self.reason is None and end == len(text):
            end -= max((k for s in (*self.stop, *self.hold) for k in range(1, len(s)) if text.endswith(s[:k])),
                       default=0)
            while end > 0 and text[end - 1] == "\ufffd":  # an incomplete character: wait for its other bytes
                end -= 1
        if end > self.sent:
            for index in self.choices:
                self.listener.on_text(index, text[self.sent:end])  # greedy copies share the text
            self.sent = end


class RowStops:
    """A stopping criterion for ``generate``: per row, whether its sequence has ended."""

    def __init__(self, rows: list[Row], eos: int | None, tokenizer: Any):
        self.rows, self.eos = rows, eos
        self._decode = lambda ids: tokenizer.decode(ids, skip_special_tokens=True)

    def __call__(self, input_ids: Any, scores: Any, **kwargs: Any) -> Any:
        import torch

        newest = input_ids[:, -1].tolist()
        done = [row.reason is not None or row.step(token, self.eos, self._decode)
                for row, token in zip(self.rows, newest)]
        return torch.tensor(done, dtype=torch.bool, device=input_ids.device)

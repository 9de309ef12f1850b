"""Completion -> text -> plan: the paper's extraction (last ``<FINAL>``), as evaluation does."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.listformat import extract_final
from sct_sdk.model import Plan, Task

if TYPE_CHECKING:
    from sct_sdk.host import Sct


def completion_text(completion: Any) -> str:
    """A trl completion as text: a string, or the assistant contents of a chat-message list."""
    if isinstance(completion, str):
        return completion
    parts = []
    for message in completion:
        if message.get("role", "assistant") != "assistant":
            continue
        content = message.get("content") or ""
        if isinstance(content, str):
            parts.append(content)
        else:  # content parts: [{"type": "text", "text": ...}, ...]
            parts.extend(p.get("text", "") for p in content if isinstance(p, dict))
    return "\n".join(parts)


def final_text(completion: Any) -> str | None:
    """The content of the completion's last ``<FINAL>...</FINAL>``, or ``None``."""
    return extract_final(completion_text(completion))


def read_plan(sct: Sct, final: str, task: Task) -> Plan | None:
    """The plan written in a ``<FINAL>`` content, or ``None`` when it is not a plan."""
    try:
        return sct.parse_plan(final, task)
    except SctError:
        return None

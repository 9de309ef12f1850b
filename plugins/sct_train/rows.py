"""Training rows (``sct data build`` output) as the datasets each trainer wants."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sct_data import MESSAGE_KEYS

from sct_sdk.errors import SctError
from sct_sdk.files import read_jsonl

#: the columns the domain rewards read (docs/rewards.md); ``domain_pddl`` is optional
REWARD_COLUMNS = ("domain", "problem_pddl", "plan")


def load_rows(
    data: str | Path, split: str = "train", limit: int | None = None, offset: int = 0
) -> list[dict[str, Any]]:
    """Rows of ``split`` in a dataset folder (``<split>.jsonl`` or ``.parquet``), or of one file:
    from row ``offset`` on (0-based), at most ``limit`` of them."""
    path = Path(data)
    if path.is_dir():
        for suffix in (".jsonl", ".parquet"):
            if (path / f"{split}{suffix}").is_file():
                path = path / f"{split}{suffix}"
                break
        else:
            raise SctError(f"{data}: no {split}.jsonl or {split}.parquet there (build one with: sct data build --out {data})")
    if not path.is_file():
        raise SctError(f"{data}: no such dataset folder or file")
    rows = _read_parquet(path) if path.suffix == ".parquet" else read_jsonl(path)
    if not rows:
        raise SctError(f"{path}: no rows")
    for number, row in enumerate(rows, 1):
        messages = row.get("messages")
        if not isinstance(messages, list) or len(messages) < 2 or messages[-1].get("role") != "assistant":
            raise SctError(f"{path}: row {number} needs 'messages' ending in an assistant turn")
    if offset >= len(rows):
        raise SctError(f"{path}: offset {offset} leaves no rows (there are {len(rows)})")
    rows = rows[offset:]
    return rows[:limit] if limit else rows


def settings_rows(settings: Any) -> list[dict[str, Any]]:
    """The rows a trainer's settings name (``data``, ``split``, ``offset``, ``limit``)."""
    return load_rows(settings.data, settings.split, settings.limit, settings.offset)


def _read_parquet(path: Path) -> list[dict[str, Any]]:
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


def rows_prompt_style(rows: list[dict[str, Any]], model: str) -> str | None:
    """The prompt style a model trained on ``rows`` learns: the rows' ``prompt_style`` (one for
    all), else the style recorded in ``model``'s directory, else ``None`` (none known)."""
    from sct_sdk.prompts import prompt_style, recorded_prompt_style

    styles = {row.get("prompt_style") for row in rows} - {None}
    if len(styles) > 1:
        raise SctError(f"the training rows mix the prompt styles {', '.join(sorted(styles))}: "
                       "a model learns one; build the data with one --prompt-style")
    if styles:
        return prompt_style(styles.pop()).name
    return recorded_prompt_style(model) if Path(model).is_dir() else None


def _first_answer(row: dict[str, Any]) -> int:
    return next(i for i, m in enumerate(row["messages"]) if m["role"] == "assistant")


def prompt_messages(row: dict[str, Any]) -> list[dict[str, Any]]:
    """Every turn before the first answer (system and user)."""
    return row["messages"][:_first_answer(row)]


def answer_text(row: dict[str, Any]) -> str:
    """The final answer's text."""
    return row["messages"][-1]["content"]


def uses_tools(rows: list[dict[str, Any]]) -> bool:
    """Whether the rows hold tool conversations (``sct data build --cot tool-critique``)."""
    return any(r.get("tools") for r in rows)


def sft_dataset(rows: list[dict[str, Any]]):
    """Conversational prompt/completion pairs: trl puts the loss on the completion only.  The
    completion of a tool conversation is every turn from the first answer on (tool calls, tool
    results, the final answer); its rows' ``tools`` go along for the chat template."""
    import datasets

    if not uses_tools(rows):
        return datasets.Dataset.from_list([{"prompt": prompt_messages(r), "completion": r["messages"][-1:]} for r in rows])
    return datasets.Dataset.from_list([
        {"prompt": _every_key(prompt_messages(r)), "completion": _every_key(r["messages"][_first_answer(r):]),
         "tools": r.get("tools")}
        for r in rows
    ])


def _every_key(messages: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Messages with every key a dataset's messages have (``sct_data.MESSAGE_KEYS``; ``None`` where
    unset): one Arrow schema for all rows."""
    return [{k: m.get(k) for k in MESSAGE_KEYS} for m in messages]


def rl_dataset(rows: list[dict[str, Any]]):
    """Prompts with the columns the reward functions read."""
    import datasets

    missing = [c for c in REWARD_COLUMNS if c not in rows[0]]
    if missing:
        raise SctError(f"the RL data needs the columns {', '.join(REWARD_COLUMNS)} of 'sct data build' "
                       f"(missing: {', '.join(missing)})")
    extra = ("domain_pddl",) if "domain_pddl" in rows[0] else ()
    return datasets.Dataset.from_list(
        [{"prompt": prompt_messages(r), **{c: r[c] for c in REWARD_COLUMNS + extra}} for r in rows]
    )

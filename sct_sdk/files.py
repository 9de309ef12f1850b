"""Small file helpers the stages share: reading with a clear error, atomic writes, claiming an
output folder, and located JSONL reading."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from .errors import SctError


def read_text(path: str | Path, *, errors: str = "strict") -> str:
    """The text of ``path`` (UTF-8); an unreadable file is an ``SctError`` naming it and why."""
    try:
        return read_bytes(path).decode("utf-8", errors=errors)
    except UnicodeDecodeError:
        raise SctError(f"{path}: not UTF-8 text") from None


def read_bytes(path: str | Path) -> bytes:
    """The bytes of ``path``; an unreadable file is an ``SctError`` naming it and why."""
    try:
        return Path(path).read_bytes()
    except OSError as exc:
        raise SctError(f"{path}: cannot read file: {exc.strerror}") from None


def claim_folder(folder: str | Path, manifest_name: str, manifest: Any, refusal: str) -> Path:
    """Make ``folder`` the home of one job: its first call writes ``manifest`` (atomically) as
    ``folder/manifest_name``; a later call with another manifest raises ``SctError("<folder>
    <refusal>")``, so a resumed job never mixes its outputs with another's."""
    folder = Path(folder)
    path = folder / manifest_name
    wanted = json.loads(json.dumps(manifest, default=str))
    if path.exists():
        try:
            old = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            raise SctError(f"{path}: not a manifest of sct (remove it or choose another --out)") from None
        if old != wanted:
            raise SctError(f"{folder} {refusal}")
        return path
    folder.mkdir(parents=True, exist_ok=True)
    return write_json_atomic(path, wanted)


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename: a kill leaves the old
    file or the new one, never half of one."""
    path = Path(path)
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)
    return path


def write_json_atomic(path: str | Path, data: Any) -> Path:
    return write_text_atomic(path, json.dumps(data, indent=2, sort_keys=True, default=str) + "\n")


def read_jsonl(path: str | Path) -> list[dict[str, Any]]:
    """The rows of a JSONL file (blank lines skipped); a bad line is reported as ``path:line``."""
    path = Path(path)
    lines = read_text(path).splitlines()
    rows = []
    for number, line in enumerate(lines, 1):
        if line.strip():
            try:
                rows.append(json.loads(line))
            except ValueError:
                raise SctError(f"{path}:{number}: not a JSON row") from None
    return rows

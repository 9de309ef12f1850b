"""Config files (TOML or JSON) read into frozen dataclasses, every field checked.

A field's allowed values come from its type (``int``, ``float``, ``str``, ``bool``, a nested
dataclass, ``X | None``, ``tuple[X, ...]``, ``dict`` for a table checked later) and, for strings, from ``choices`` in the
field's metadata.  Every error names the file and the dotted field and says what is allowed:

    sft.toml: config field 'sft.precision': 'fp8' is not allowed (allowed: auto, fp32, bf16, fp16)
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
import types
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeVar

from .errors import ConfigError, SctError
from .files import read_text

T = TypeVar("T")


def choice(default: Any, *choices: str) -> Any:
    """A dataclass field whose value must be one of ``choices``."""
    return dataclasses.field(default=default, metadata={"choices": choices})


def check_choice(where: str, value: str, choices: Sequence[str]) -> None:
    """``ConfigError`` for field ``where`` unless ``value`` is one of ``choices`` (for choices
    known only later than the file is read, e.g. registered components)."""
    if value not in choices:
        raise ConfigError(where, f"'{value}' is not allowed (allowed: {', '.join(choices)})")


def name_values(pairs: tuple[str, ...] | list[str], option: str) -> dict[str, Any]:
    """``NAME=VALUE`` command-line pairs (``--option host=10.0.0.2 --option speed=0.1``) as a
    mapping, each value read as JSON where it is JSON and kept as a string where not."""
    out: dict[str, Any] = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name:
            raise SctError(f"{option} {pair!r}: write NAME=VALUE")
        try:
            out[name] = json.loads(value)
        except json.JSONDecodeError:
            out[name] = value
    return out


def read_config_file(path: str | Path) -> dict[str, Any]:
    """The mapping in a ``.toml`` or ``.json`` file; a syntax error says where."""
    path = Path(path)
    if path.suffix not in (".toml", ".json"):
        raise SctError(f"{path}: a config file is .toml or .json, not '{path.suffix or 'no suffix'}'")
    text = read_text(path)
    if path.suffix == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise SctError(f"{path}:{exc.lineno}:{exc.colno}: not valid JSON: {exc.msg}") from None
    else:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise SctError(f"{path}: not valid TOML: {exc}") from None
    if not isinstance(data, dict):
        raise SctError(f"{path}: a config file holds a table (mapping) at the top")
    return data


def load_config(cls: type[T], path: str | Path, overrides: dict[str, Any] | None = None) -> T:
    """``cls`` from the config file ``path`` (with ``overrides`` on top); errors start with the path."""
    data = read_config_file(path)
    data.update(overrides or {})
    try:
        return from_mapping(cls, data)
    except SctError as exc:
        raise SctError(f"{path}: {exc}") from None


def from_mapping(cls: type[T], data: dict[str, Any], prefix: str = "") -> T:
    """``cls(**data)`` with every value checked against its field's type; unknown keys refused."""
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    hints = typing.get_type_hints(cls)
    for key in data:
        if key not in fields:
            raise ConfigError(prefix + str(key), f"unknown field (allowed: {', '.join(fields)})")
    values = {}
    for name, f in fields.items():
        where = prefix + name
        if name not in data:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ConfigError(where, "missing (this field has no default)")
            continue
        values[name] = _convert(hints[name], data[name], where, f.metadata.get("choices"))
    try:
        return cls(**values)
    except ConfigError as exc:
        raise ConfigError(prefix + exc.field, exc.detail) from None
    except SctError as exc:
        raise SctError(f"{prefix.rstrip('.') or cls.__name__}: {exc}") from None


def merge(base: dict[str, Any], top: dict[str, Any]) -> dict[str, Any]:
    """``base`` with ``top``'s values on top, tables merged key by key (``top`` wins)."""
    out = dict(base)
    for key, value in top.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def to_mapping(value: Any) -> dict[str, Any]:
    """A config dataclass as plain JSON-able data (``None`` values dropped, so TOML can hold it)."""
    return _drop_none(dataclasses.asdict(value))


def _drop_none(data: Any) -> Any:
    if isinstance(data, dict):
        return {k: _drop_none(v) for k, v in data.items() if v is not None}
    if isinstance(data, (list, tuple)):
        return [_drop_none(v) for v in data]
    return data


def _convert(hint: Any, value: Any, where: str, choices: tuple[str, ...] | None) -> Any:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        options = [a for a in typing.get_args(hint) if a is not type(None)]
        if value is None:  # JSON null; TOML has none: leave the field out for its default
            return None
        return _convert(options[0], value, where, choices)
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, dict):
            raise ConfigError(where, f"expected a table of fields ({', '.join(f.name for f in dataclasses.fields(hint))}), "
                                     f"got {value!r}")
        return from_mapping(hint, value, where + ".")
    if origin is dict or hint is dict:
        if not isinstance(value, dict):
            raise ConfigError(where, f"expected a table of fields, got {value!r}")
        return dict(value)
    if origin is tuple:
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, (list, tuple)):
            raise ConfigError(where, f"expected a list, got {value!r}")
        item = typing.get_args(hint)[0]
        return tuple(_convert(item, v, f"{where}[{i}]", choices) for i, v in enumerate(value))
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(where, f"expected true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(where, f"expected an integer, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(where, f"expected a number, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(where, f"expected a string, got {value!r}")
        if choices:
            check_choice(where, value, choices)
        return value
    if hint is Any:
        return value
    raise TypeError(f"{where}: unsupported config field type {hint!r}")

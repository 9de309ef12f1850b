"""Plugin loading: entry points of the ``sct`` group, allow/block lists and tracing.

Environment variables:

- ``SCT_LOAD_PLUGINS``: comma-separated entry-point names; when set, only these load.
- ``SCT_DISABLE_PLUGINS``: comma-separated entry-point names that never load.
- ``SCT_TRACE_PLUGINS``: when set (non-empty, not ``0``), every hook call is written to stderr.
- ``SCT_ENTRY_POINTS=importlib``: find entry points with ``importlib.metadata`` (it also sees
  distributions inside zip files and from custom finders) instead of the faster folder scan.
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass, field
from importlib import import_module
from typing import Iterable, Iterator, Mapping

import pluggy

from . import hookspecs
from .errors import PluginError

ENTRY_POINT_GROUP = "sct"


@dataclass
class PluginRecord:
    """What the manager knows about one registered plugin."""

    name: str
    version: str | None = None
    distribution: str | None = None
    hooks: list[str] = field(default_factory=list)

    def to_dict(self) -> dict:
        return {"name": self.name, "version": self.version, "distribution": self.distribution, "hooks": self.hooks}


@dataclass(frozen=True)
class EntryPoint:
    """One ``name = module[:attr]`` line of an installed distribution's ``entry_points.txt``."""

    name: str
    value: str
    distribution: str | None = None
    version: str | None = None

    def load(self) -> object:
        module, _, attr = self.value.partition(":")
        obj = import_module(module.strip())
        for part in filter(None, attr.strip().split(".")):
            obj = getattr(obj, part)
        return obj


def _normalized(name: str) -> str:
    return re.sub(r"[-_.]+", "_", name).lower()


def _group_lines(text: str, group: str) -> Iterator[tuple[str, str]]:
    """The ``name = value`` lines of section ``[group]`` of an ``entry_points.txt``."""
    inside = False
    for raw in text.splitlines():
        line = raw.strip()
        if not line or line[0] in "#;":
            continue
        if line.startswith("["):
            inside = line.strip("[]").strip() == group
        elif inside and "=" in line:
            name, _, value = line.partition("=")
            yield name.strip(), value.strip()


def _name_version(info: str) -> tuple[str | None, str | None]:
    """``Name`` and ``Version`` from the header of a distribution's METADATA (or PKG-INFO)."""
    name = version = None
    for file in ("METADATA", "PKG-INFO"):
        try:
            with open(os.path.join(info, file), encoding="utf-8", errors="replace") as handle:
                for line in handle:
                    if not line.strip():
                        break
                    key, _, value = line.partition(":")
                    if key.lower() == "name":
                        name = value.strip()
                    elif key.lower() == "version":
                        version = value.strip()
            return name, version
        except OSError:
            continue
    return name, version


def entry_points(group: str = ENTRY_POINT_GROUP, path: Iterable[str] | None = None) -> list[EntryPoint]:
    """The entry points of ``group`` of the distributions installed on ``path`` (``sys.path``),
    as ``importlib.metadata.entry_points(group=...)`` finds them (each distribution once, the
    first on the path winning) without importing ``importlib.metadata`` and its email parser,
    which alone cost more than the rest of ``sct --help``."""
    if os.environ.get("SCT_ENTRY_POINTS") == "importlib":  # distributions in zip files or from other finders
        from importlib.metadata import entry_points as metadata_entry_points

        return [EntryPoint(ep.name, ep.value, ep.dist.metadata["Name"] if ep.dist else None,
                           ep.dist.version if ep.dist else None) for ep in metadata_entry_points(group=group)]
    seen: set[str] = set()
    found: list[EntryPoint] = []
    for folder in sys.path if path is None else path:
        try:
            names = os.listdir(folder or ".")
        except OSError:  # a zip file, or gone
            continue
        for entry in names:
            if not entry.endswith((".dist-info", ".egg-info")):
                continue
            key = _normalized(entry.rsplit(".", 1)[0].split("-", 1)[0])
            if key in seen:
                continue
            info = os.path.join(folder or ".", entry)
            seen.add(key)
            try:
                with open(os.path.join(info, "entry_points.txt"), encoding="utf-8") as handle:
                    text = handle.read()
            except OSError:
                continue
            if f"[{group}]" not in text:
                continue
            lines = list(_group_lines(text, group))
            if lines:
                dist, version = _name_version(info)
                found += [EntryPoint(name, value, dist, version) for name, value in lines]
    return found


def _names(value: str | None) -> set[str] | None:
    if value is None or not value.strip():
        return None
    return {n.strip() for n in value.split(",") if n.strip()}


def create_plugin_manager(
    *,
    load_entrypoints: bool = True,
    plugins: Iterable[object] = (),
    env: Mapping[str, str] | None = None,
) -> pluggy.PluginManager:
    """A new, independent plugin manager with the sct hookspecs.

    ``load_entrypoints`` loads installed plugins (filtered by ``SCT_LOAD_PLUGINS`` and
    ``SCT_DISABLE_PLUGINS``); ``plugins`` are registered in addition, e.g. in tests or
    when embedding sct in another framework.
    """
    env = os.environ if env is None else env
    pm = pluggy.PluginManager(ENTRY_POINT_GROUP)
    pm.add_hookspecs(hookspecs)
    pm.sct_records = {}  # type: ignore[attr-defined]
    if load_entrypoints:
        allow = _names(env.get("SCT_LOAD_PLUGINS"))
        block = _names(env.get("SCT_DISABLE_PLUGINS")) or set()
        for ep in sorted(entry_points(ENTRY_POINT_GROUP), key=lambda e: e.name):
            if (allow is not None and ep.name not in allow) or ep.name in block:
                continue
            if pm.get_plugin(ep.name) is not None:
                continue  # the same name installed twice: the first one wins
            try:
                module = ep.load()
            except Exception as exc:  # name the culprit and the way around it
                raise PluginError(
                    f"plugin '{ep.name}' ({ep.value}) failed to load: {exc}; "
                    f"disable it with SCT_DISABLE_PLUGINS={ep.name}"
                ) from exc
            pm.register(module, name=ep.name)
            pm.sct_records[ep.name] = PluginRecord(ep.name, ep.version, ep.distribution)  # type: ignore[attr-defined]
    for plugin in plugins:
        pm.register(plugin)
    pm.check_pending()
    if env.get("SCT_TRACE_PLUGINS", "") not in ("", "0"):
        pm.trace.root.setwriter(sys.stderr.write)
        pm.enable_tracing()
    return pm


def plugin_records(pm: pluggy.PluginManager) -> list[PluginRecord]:
    """Every registered plugin with its version and the hooks it implements, by name."""
    known: dict[str, PluginRecord] = getattr(pm, "sct_records", {})
    out = []
    for name, plugin in pm.list_name_plugin():
        if plugin is None:
            continue
        record = known.get(name) or PluginRecord(name=name)
        record.hooks = sorted(h.name for h in (pm.get_hookcallers(plugin) or []))
        out.append(record)
    return sorted(out, key=lambda r: r.name)

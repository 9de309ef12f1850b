"""Plugin loading: entry points of the ``sct`` group, allow/block lists and tracing.

Environment variables:

- ``SCT_LOAD_PLUGINS``: comma-separated entry-point names; when set, only these load.
- ``SCT_DISABLE_PLUGINS``: comma-separated entry-point names that never load.
- ``SCT_TRACE_PLUGINS``: when set (non-empty, not ``0``), every hook call is written to stderr.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from typing import Iterable, Mapping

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
        for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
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
            dist = getattr(ep, "dist", None)
            pm.sct_records[ep.name] = PluginRecord(  # type: ignore[attr-defined]
                ep.name, dist.version if dist else None, dist.metadata["Name"] if dist else None
            )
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

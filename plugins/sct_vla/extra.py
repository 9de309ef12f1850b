"""The ``vla`` extra's modules, imported when first used: a clear error where it is missing."""

from __future__ import annotations

from types import ModuleType

from sct_sdk.extras import need as need_extra


def need(module: str) -> ModuleType:
    """``module``, or an ``SctError`` naming the install (``pip install 'sct[vla]'``)."""
    return need_extra(module, "the policy link", "vla")

"""The ``ur`` extra's modules, imported when first used: a clear error where one is missing."""

from __future__ import annotations

from types import ModuleType

from sct_sdk.extras import need as need_extra


def need(module: str) -> ModuleType:
    """``module``, or an ``SctError`` naming the install (``pip install 'sct[ur]'``)."""
    return need_extra(module, "the UR5e backend", "ur")

"""The ``vla`` extra's modules, imported when first used: a clear error where it is missing."""

from __future__ import annotations

import importlib
from types import ModuleType

from sct_sdk.errors import SctError

INSTALL = "pip install 'sct[vla]'"


def need(module: str) -> ModuleType:
    """``module``, or an ``SctError`` naming the install."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise SctError(f"the policy link needs {module.partition('.')[0]}: {INSTALL}") from None

"""Optional dependencies, imported when first used: a missing one is an ``SctError`` naming the
extra that installs it."""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import SctError


def need(module: str, user: str, extra: str) -> ModuleType:
    """``module``, or ``SctError("{user} needs {top package}: pip install 'sct[{extra}]'")``."""
    try:
        return importlib.import_module(module)
    except ImportError:
        raise SctError(f"{user} needs {module.partition('.')[0]}: pip install 'sct[{extra}]'") from None

"""The optional C extension ``_relaxed`` (native hFF and first achievers).

It is built by ``pip install`` where a C compiler is available; without it, or with the
environment variable ``SCT_PURE_PYTHON=1``, the pure-Python exploration runs instead.  Both
give identical results.
"""

from __future__ import annotations

import os
from types import ModuleType


def relaxed_module() -> ModuleType | None:
    """The compiled ``_relaxed`` module, or None (not built, or the fallback is forced)."""
    if os.environ.get("SCT_PURE_PYTHON") == "1":
        return None
    try:
        from . import _relaxed
    except ImportError:
        return None
    return _relaxed

"""The one place litellm is imported: lazily, quietly, without fetching its price list online."""

from __future__ import annotations

import os
from types import ModuleType


def litellm() -> ModuleType:
    """The litellm module, configured for sct on first use.

    ``LITELLM_LOCAL_MODEL_COST_MAP`` defaults to ``True`` (use the cost map litellm ships
    instead of downloading one at import); litellm's debug banners stay off stdout.
    """
    os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
    import litellm as module

    module.suppress_debug_info = True
    return module

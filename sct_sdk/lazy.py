"""Lazy package exports (PEP 562): a package names what it exports and where it lives, and each
name is imported on first use, so importing the package (and a plugin's entry-point module
inside it) stays cheap.

    # sct_example/__init__.py
    from sct_sdk.lazy import lazy_exports

    _EXPORTS = {"Planner": "planner", "solve": "planner"}
    __all__ = sorted(_EXPORTS)
    __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

A name that is not exported but is a submodule (``package.sub``) imports that submodule, as
attribute access after an eager ``from .sub import x`` used to find it.
"""

from __future__ import annotations

import sys
from importlib import import_module
from typing import Any, Callable, Mapping


def lazy_exports(package: str, exports: Mapping[str, str]) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for ``package`` whose names ``exports`` maps to the
    submodule (relative, without the dot) that defines each."""

    def __getattr__(name: str) -> Any:
        where = exports.get(name)
        if where is not None:
            value = getattr(import_module(f".{where}", package), name)
            setattr(sys.modules[package], name, value)  # later lookups skip this function
            return value
        if not name.startswith("__"):
            try:
                return import_module(f".{name}", package)
            except ModuleNotFoundError as exc:
                if exc.name != f"{package}.{name}":
                    raise
        raise AttributeError(f"module '{package}' has no attribute '{name}'")

    def __dir__() -> list[str]:
        return sorted({*vars(sys.modules[package]), *exports})

    return __getattr__, __dir__

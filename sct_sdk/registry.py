"""Named collections of the components plugins register (planners, validators, ...)."""

from __future__ import annotations

from typing import Generic, Iterator, TypeVar

from .errors import PluginError, UnknownComponentError

T = TypeVar("T")


class Registry(Generic[T]):
    """Components of one kind, by name; filled by a ``sct_register_*`` hook."""

    def __init__(self, kind: str):
        self.kind = kind
        self._items: dict[str, T] = {}

    def add(self, component: T, name: str | None = None) -> None:
        """Register ``component`` under ``name`` (default: its ``name`` attribute)."""
        key = name or getattr(component, "name", None)
        if not key:
            raise PluginError(f"a {self.kind} was registered without a name: {component!r}")
        if key in self._items:
            raise PluginError(f"two plugins register a {self.kind} named '{key}'")
        self._items[key] = component

    def get(self, name: str) -> T:
        """The component called ``name``; the error lists the names that exist."""
        try:
            return self._items[name]
        except KeyError:
            known = ", ".join(sorted(self._items)) or "none installed"
            raise UnknownComponentError(f"unknown {self.kind} '{name}' (available: {known})") from None

    def names(self) -> list[str]:
        return sorted(self._items)

    def __contains__(self, name: object) -> bool:
        return name in self._items

    def __iter__(self) -> Iterator[T]:
        return iter(self._items.values())

    def __len__(self) -> int:
        return len(self._items)

"""The ``tabletop`` domain (the paper's real-robot vocabulary), a built-in domain source."""

from __future__ import annotations

from importlib import resources
from typing import Any

from sct_sdk.model import Domain

FILENAME = "tabletop.pddl"


class TabletopDomain:
    """``DomainSource`` of ``domains/tabletop.pddl``."""

    name = "tabletop"

    def text(self) -> str:
        return resources.files("sct_robot").joinpath("domains", FILENAME).read_text(encoding="utf-8")

    def load_domain(self, **options: Any) -> Domain:
        from sct_pddl import parse_domain

        return parse_domain(self.text(), f"sct_robot/domains/{FILENAME}")

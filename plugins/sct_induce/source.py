"""The ``induced`` domain source: a domain a language model writes, checked, repaired and pruned."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from sct_sdk.components import LanguageModel
from sct_sdk.errors import ConfigError
from sct_sdk.model import Domain

from .demos import InductionInput, load_input
from .loop import InductionFailed, InductionOptions, induce

if TYPE_CHECKING:
    from sct_sdk.host import Sct


@dataclass(frozen=True)
class InducedDomainSource:
    """``load_domain(model=..., description=..., demonstrations=..., options=...)``.

    ``model`` is a ``LanguageModel`` or a model spec; ``demonstrations`` an ``InductionInput``
    or the JSON text of a demonstrations file.  Raises ``InductionFailed`` (its ``result`` holds
    the report) when the loop gives up.
    """

    name: str = "induced"
    #: the ``Sct`` the domain is induced for (it resolves model specs, parses and checks domains)
    sct: "Sct" = field(kw_only=True, compare=False, repr=False)

    def load_domain(self, **options: Any) -> Domain:
        sct = self.sct
        model = options.get("model")
        if model is None:
            raise ConfigError("model", "the 'induced' domain source needs a language model")
        if not isinstance(model, LanguageModel):
            model = sct.model(str(model))
        source = options.get("demonstrations")
        if not isinstance(source, InductionInput):
            source = load_input(options.get("description", ""), source)
        result = induce(sct, model, source, options.get("options", InductionOptions()))
        if not result.success:
            raise InductionFailed(result)
        return result.domain

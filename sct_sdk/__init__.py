"""sct: the Self-CriTeach SDK core (data model, hooks, plugin manager, stage facade).

Importing this package is cheap: its names load on first use, and heavy libraries only inside the
plugins that use them.
"""

from typing import TYPE_CHECKING

from .errors import ConfigError, PDDLError, PlanFormatError, SctError, UnknownComponentError, UnsupportedPDDLError
from .lazy import lazy_exports

_EXPORTS = {
    "hookimpl": "hookspecs", "Sct": "host", "default_sct": "host", "create_plugin_manager": "plugins",
    **dict.fromkeys(("ActionSchema", "Atom", "Condition", "Domain", "Parameter", "Plan", "PredicateDef", "Problem",
                     "State", "Step", "Task"), "model"),
    **dict.fromkeys(("SearchResult", "SearchTrace", "SolveOptions", "SolveStatus", "TraceStep"), "planners"),
    "Recipe": "recipes", "Stage": "recipes",
    **dict.fromkeys(("FailureKind", "StepFailure", "ValidationResult"), "validators"),
}

if TYPE_CHECKING:
    from .hookspecs import hookimpl
    from .host import Sct, default_sct
    from .model import ActionSchema, Atom, Condition, Domain, Parameter, Plan, PredicateDef, Problem, State, Step, Task
    from .planners import SearchResult, SearchTrace, SolveOptions, SolveStatus, TraceStep
    from .plugins import create_plugin_manager
    from .recipes import Recipe, Stage
    from .validators import FailureKind, StepFailure, ValidationResult

# Names load on first use (PEP 562): ``import sct_sdk`` imports neither pluggy nor the data model.
__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__version__ = "0.1.0"

__all__ = [
    "ActionSchema", "Atom", "Condition", "ConfigError", "Domain", "FailureKind", "PDDLError", "Parameter",
    "Plan", "PlanFormatError", "PredicateDef", "Problem", "Recipe", "SctError", "Sct", "SearchResult", "SearchTrace",
    "SolveOptions", "SolveStatus", "Stage", "State", "Step", "StepFailure", "Task", "TraceStep", "UnknownComponentError",
    "UnsupportedPDDLError", "ValidationResult", "create_plugin_manager", "default_sct", "hookimpl",
]

"""sct: the Self-CriTeach SDK core (data model, hooks, plugin manager, stage facade).

Importing this package is cheap: heavy libraries load only inside the plugins that use them.
"""

from .errors import ConfigError, PDDLError, PlanFormatError, SctError, UnknownComponentError, UnsupportedPDDLError
from .hookspecs import hookimpl
from .host import Sct, default_sct
from .model import ActionSchema, Atom, Condition, Domain, Parameter, Plan, PredicateDef, Problem, State, Step, Task
from .planners import SearchResult, SearchTrace, SolveOptions, SolveStatus, TraceStep
from .plugins import create_plugin_manager
from .recipes import Recipe, Stage
from .validators import FailureKind, StepFailure, ValidationResult

__version__ = "0.1.0"

__all__ = [
    "ActionSchema", "Atom", "Condition", "ConfigError", "Domain", "FailureKind", "PDDLError", "Parameter",
    "Plan", "PlanFormatError", "PredicateDef", "Problem", "Recipe", "SctError", "Sct", "SearchResult", "SearchTrace",
    "SolveOptions", "SolveStatus", "Stage", "State", "Step", "StepFailure", "Task", "TraceStep", "UnknownComponentError",
    "UnsupportedPDDLError", "ValidationResult", "create_plugin_manager", "default_sct", "hookimpl",
]

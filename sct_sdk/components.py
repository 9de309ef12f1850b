"""Contracts of the component kinds that plugins register, besides planners and validators.

Each is a ``typing.Protocol``: a plugin needs no base class, only these attributes.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Iterable, Protocol, Sequence, runtime_checkable

from .errors import SctError
from .model import Domain, Plan, Problem, State, Task


@runtime_checkable
class DomainSource(Protocol):
    """Produces a planning domain: a built-in one, a file, or one a language model writes.

    A source of a fixed PDDL domain may also have ``text() -> str``, its PDDL text: the
    stages that write domain files or parse them again (``sct suite build``, ``sct data
    build --domain NAME``, the tasks of a suite's families) need it.  ``name`` is the
    domain's name, and ``<name>.pddl`` the ``domain_file`` of task families over it.
    """

    name: str

    def load_domain(self, **options: Any) -> Domain: ...


def check_options(component: str, options: Iterable[str], allowed: Sequence[str]) -> None:
    """An ``SctError`` for the first of ``options`` (names) not in ``allowed``:
    ``the pybullet robot backend takes no option 'x' (options: scene, world, ...)``."""
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise SctError(f"the {component} takes no option '{unknown[0]}' (options: {', '.join(allowed)})")


def domain_source_text(source: DomainSource) -> str:
    """The PDDL text of a domain source (its optional ``text()``); an ``SctError`` for one without."""
    text = getattr(source, "text", None)
    if not callable(text):
        raise SctError(f"domain source '{source.name}' has no PDDL text (no text() method); "
                       "give the domain as a PDDL file")
    return text()


@runtime_checkable
class ProblemSampler(Protocol):
    """Draws problems of a domain, e.g. to a target plan-length distribution."""

    name: str

    def sample(self, domain: Domain, n: int, *, seed: int = 0, **options: Any) -> Iterable[Problem]: ...


@runtime_checkable
class CotWriter(Protocol):
    """Turns a solved problem into chain-of-thought text."""

    name: str

    def write(self, task: Task, plan: Plan, trace: Any = None) -> str: ...


@runtime_checkable
class RewardFunction(Protocol):
    """A reward with trl's reward-function signature, so it plugs into trl unchanged."""

    __name__: str

    def __call__(self, prompts: Sequence[Any], completions: Sequence[Any], **kwargs: Any) -> list[float]: ...


@runtime_checkable
class LanguageModel(Protocol):
    """A chat model (any provider through litellm, or a local model directory).

    ``chat`` takes OpenAI-style ``messages`` and options (``tools``, ``temperature``,
    ``max_tokens``, ``n``, ...) and returns an OpenAI-style chat completion: a mapping or
    object with ``choices[i].message`` (``content``, ``tool_calls``), ``choices[i].finish_reason``
    and ``usage`` (``prompt_tokens``, ``completion_tokens``), as litellm's ``ModelResponse``.
    """

    name: str

    def chat(self, messages: list[dict], **options: Any) -> Any: ...


@runtime_checkable
class PerceptionBackend(Protocol):
    """Reads the symbolic state of a scene (camera + VLM, simulator ground truth, ...)."""

    name: str

    def perceive(self, task: Task, **options: Any) -> State: ...


@runtime_checkable
class RobotBackend(Protocol):
    """Executes the skills a plan's actions stand for (PyBullet, UR5e, ...)."""

    name: str

    def execute(self, task: Task, plan: Plan, **options: Any) -> "ExecutionReport": ...


@dataclass(frozen=True)
class ExecutionReport:
    """What a robot backend did with a plan."""

    completed: int  # steps executed successfully
    total: int
    ok: bool
    message: str = ""
    data: dict = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The report as JSON data: ``data`` keeps the values JSON can hold (not a ``World``)."""
        import json

        def plain(value: Any) -> bool:
            try:
                json.dumps(value)
            except (TypeError, ValueError):
                return False
            return True

        return {"ok": self.ok, "completed": self.completed, "total": self.total, "message": self.message,
                "data": {key: value for key, value in self.data.items() if plain(value)}}

"""``Sct``: a typed facade over one plugin manager; the object library users hold."""

from __future__ import annotations

from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

import pluggy

from .errors import SctError, UnknownComponentError
from .events import Event
from .model import Domain, Plan, Problem, Task
from .planners import SearchResult, SolveOptions
from .plugins import create_plugin_manager
from .registry import Registry

if TYPE_CHECKING:
    from .validators import ValidationResult


class Sct:
    """Components registered by the plugins of one plugin manager, and the stages over them.

    ``Sct()`` loads the installed plugins; ``Sct(create_plugin_manager(load_entrypoints=False,
    plugins=[...]))`` gives an isolated instance, e.g. inside an agent framework or a test.
    """

    def __init__(self, pm: pluggy.PluginManager | None = None):
        self.pm = pm if pm is not None else create_plugin_manager()
        self.pm.hook.sct_startup.call_historic(kwargs={"sct": self})

    @property
    def hook(self) -> Any:
        return self.pm.hook

    def _collect(self, kind: str, hook: Callable[..., Any], **kwargs: Any) -> Registry:
        registry: Registry = Registry(kind)
        hook(sct=self, register=registry.add, **kwargs)
        return registry

    # --- registries, each filled once on first use ---------------------------------------
    @cached_property
    def planners(self) -> Registry:
        return self._collect("planner", self.hook.sct_register_planners)

    @cached_property
    def validators(self) -> Registry:
        return self._collect("validator", self.hook.sct_register_validators)

    @cached_property
    def domain_sources(self) -> Registry:
        return self._collect("domain source", self.hook.sct_register_domain_sources)

    @cached_property
    def problem_samplers(self) -> Registry:
        return self._collect("problem sampler", self.hook.sct_register_problem_samplers)

    @cached_property
    def cot_writers(self) -> Registry:
        return self._collect("CoT writer", self.hook.sct_register_cot_writers)

    @cached_property
    def reward_functions(self) -> Registry:
        registry: Registry = Registry("reward function")
        self.hook.sct_register_reward_functions(
            sct=self, register=lambda f, name=None: registry.add(f, name or f.__name__)
        )
        return registry

    @cached_property
    def models(self) -> Registry:
        return self._collect("model", self.hook.sct_register_models)

    @cached_property
    def perception_backends(self) -> Registry:
        return self._collect("perception backend", self.hook.sct_register_perception_backends)

    @cached_property
    def robot_backends(self) -> Registry:
        return self._collect("robot backend", self.hook.sct_register_robot_backends)

    @cached_property
    def tools(self) -> Registry:
        return self._collect("tool", self.hook.sct_register_tools)

    @cached_property
    def recipes(self) -> Registry:
        return self._collect("recipe", self.hook.sct_register_recipes)

    def model(self, spec: str) -> Any:
        """A language model by registered name, else by a model string a plugin resolves."""
        if spec in self.models:
            return self.models.get(spec)
        model = self.hook.sct_resolve_model(sct=self, spec=spec)
        if model is None:
            known = ", ".join(self.models.names()) or "none registered"
            raise UnknownComponentError(
                f"no plugin resolves the model '{spec}' (registered models: {known}; "
                "model strings need the litellm plugin: pip install 'sct[llm]')"
            )
        return model

    # --- PDDL and plans ---------------------------------------------------------------------
    def parse_domain(self, text: str, filename: str = "<string>") -> Domain:
        """Parse a PDDL domain (any text a language model wrote: it is normalised first)."""
        domain = self.hook.sct_parse_domain(text=text, filename=filename)
        if domain is None:
            raise SctError("no installed plugin parses PDDL domains (is the 'pddl' plugin disabled?)")
        return domain

    def parse_problem(self, text: str, domain: Domain, filename: str = "<string>") -> Problem:
        """Parse a PDDL problem of ``domain``."""
        problem = self.hook.sct_parse_problem(text=text, filename=filename, domain=domain)
        if problem is None:
            raise SctError("no installed plugin parses PDDL problems (is the 'pddl' plugin disabled?)")
        return problem

    def load_task(self, domain_file: str | Path, problem_file: str | Path) -> Task:
        """Read and parse a domain file and a problem file."""
        domain = self.parse_domain(_read(domain_file), str(domain_file))
        return Task(domain, self.parse_problem(_read(problem_file), domain, str(problem_file)))

    def write_domain(self, domain: Domain) -> str:
        text = self.hook.sct_write_domain(domain=domain)
        if text is None:
            raise SctError("no installed plugin writes domains")
        return text

    def write_problem(self, problem: Problem, domain: Domain) -> str:
        text = self.hook.sct_write_problem(problem=problem, domain=domain)
        if text is None:
            raise SctError("no installed plugin writes problems")
        return text

    def parse_plan(self, text: str, task: Task | None = None) -> Plan:
        """Read a plan: IPC plan file, the paper's list format, or text holding ``<FINAL>``."""
        plan = self.hook.sct_parse_plan(text=text, task=task)
        if plan is None:
            raise SctError("no installed plugin reads this plan format")
        return plan

    # --- stages --------------------------------------------------------------------------------
    def solve(self, task: Task, planner: str = "gbfs", **options: Any) -> SearchResult:
        """Solve ``task`` with the named planner; ``options`` are ``SolveOptions`` fields."""
        return self.planners.get(planner).solve(task, SolveOptions(**options))

    def validate(self, task: Task, plan: Plan, validator: str = "sct") -> "ValidationResult":
        """Simulate ``plan`` on ``task`` and score it."""
        return self.validators.get(validator).validate(task, plan)

    def emit(self, kind: str, stage: str, message: str = "", **fields: Any) -> None:
        """Send a progress/report event to every plugin that listens."""
        self.hook.sct_on_event(event=Event(kind=kind, stage=stage, message=message, **fields))


def _read(path: str | Path) -> str:
    try:
        return Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise SctError(f"{path}: cannot read file: {exc.strerror}") from None


_default: Sct | None = None


def default_sct() -> Sct:
    """The process-wide instance the CLI uses, with every installed plugin loaded."""
    global _default
    if _default is None:
        _default = Sct()
    return _default

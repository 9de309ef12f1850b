"""``Sct``: a typed facade over one plugin manager; the object library users hold."""

from __future__ import annotations

from dataclasses import replace
from functools import cached_property
from pathlib import Path
from dataclasses import fields
from typing import TYPE_CHECKING, Any, Callable, TypeVar

import pluggy

from .errors import SctError, UnknownComponentError
from .plugins import create_plugin_manager
from .registry import Registry

if TYPE_CHECKING:  # the data model loads on first use: ``sct --help`` needs none of it
    from .model import Domain, Plan, Problem, Task
    from .planners import Planner, SearchResult, SolveOptions
    from .components import (
        CotWriter,
        DomainSource,
        LanguageModel,
        PerceptionBackend,
        ProblemSampler,
        RewardFunction,
        RobotBackend,
    )
    from .progress import ProgressTask
    from .recipes import Recipe
    from .suites import Suite
    from .tools import Tool
    from .trainers import Trainer
    from .validators import ValidationResult, Validator

T = TypeVar("T")


def _solve_options() -> tuple[str, ...]:
    """The field names of ``SolveOptions``."""
    from .planners import SolveOptions

    return tuple(f.name for f in fields(SolveOptions))


def __getattr__(name: str) -> Any:  # ``SOLVE_OPTIONS`` without importing the planners at import
    if name == "SOLVE_OPTIONS":
        return _solve_options()
    raise AttributeError(f"module 'sct_sdk.host' has no attribute '{name}'")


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

    def _collect(self, kind: str, hook: Callable[..., Any], key: Callable[[Any], str] | None = None) -> Registry[Any]:
        """A registry of ``kind`` filled by ``hook``; ``key`` names a component (default: its
        ``name`` attribute; an explicit ``register(component, name)`` wins)."""
        registry: Registry[Any] = Registry(kind)
        if key is None:
            hook(sct=self, register=registry.add)
        else:
            hook(sct=self, register=lambda c, name=None: registry.add(c, name or key(c)))
        return registry

    # --- registries, each filled once on first use ---------------------------------------
    @cached_property
    def planners(self) -> "Registry[Planner]":
        return self._collect("planner", self.hook.sct_register_planners)

    @cached_property
    def validators(self) -> "Registry[Validator]":
        return self._collect("validator", self.hook.sct_register_validators)

    @cached_property
    def domain_sources(self) -> "Registry[DomainSource]":
        return self._collect("domain source", self.hook.sct_register_domain_sources)

    @cached_property
    def suites(self) -> "Registry[Suite]":
        return self._collect("suite", self.hook.sct_register_suites)

    @cached_property
    def problem_samplers(self) -> "Registry[ProblemSampler]":
        """The registered problem samplers and, as each is one, the registered suites."""
        registry = self._collect("problem sampler", self.hook.sct_register_problem_samplers)
        for suite in self.suites:
            registry.add(suite)
        return registry

    @cached_property
    def cot_writers(self) -> "Registry[CotWriter]":
        return self._collect("CoT writer", self.hook.sct_register_cot_writers)

    @cached_property
    def reward_functions(self) -> "Registry[RewardFunction]":
        return self._collect("reward function", self.hook.sct_register_reward_functions, key=lambda f: f.__name__)

    @cached_property
    def models(self) -> "Registry[LanguageModel]":
        return self._collect("model", self.hook.sct_register_models)

    @cached_property
    def perception_backends(self) -> "Registry[PerceptionBackend]":
        return self._collect("perception backend", self.hook.sct_register_perception_backends)

    @cached_property
    def robot_backends(self) -> "Registry[RobotBackend]":
        return self._collect("robot backend", self.hook.sct_register_robot_backends)

    @cached_property
    def tools(self) -> "Registry[Tool]":
        return self._collect("tool", self.hook.sct_register_tools)

    @cached_property
    def recipes(self) -> "Registry[Recipe]":
        return self._collect("recipe", self.hook.sct_register_recipes)

    @cached_property
    def trainers(self) -> "Registry[Trainer]":
        """Trainers by the stage kind they run (``sft``, ``rl``, ``dpo``, ...)."""
        return self._collect("trainer", self.hook.sct_register_trainers, key=lambda t: t.kind)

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
        from .model import Task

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
    def solve(self, task: Task, planner: str = "gbfs", options: SolveOptions | None = None,
              **fields: Any) -> SearchResult:
        """Solve ``task`` with the named planner.  ``options`` (a ``SolveOptions``) or its fields
        as keywords (``optimal=True, timeout_s=10``); a name that is no field is an ``SctError``
        listing the valid ones.  ``timeout_s`` and ``memory_limit_mb`` bound the whole run,
        grounding included, and count from the start of an active ``sct_sdk.budget.Budget``
        where there is one (``sct solve`` starts one before parsing); a limit ends the run as a
        ``timeout`` / ``memory-limit`` result whose ``phase`` and message name where it was met."""
        from .planners import SolveOptions

        names = _solve_options()
        unknown = sorted(set(fields) - set(names))
        if unknown:
            raise SctError(f"unknown solve option{'s' if len(unknown) > 1 else ''} {', '.join(unknown)} "
                           f"(valid: {', '.join(names)})")
        chosen = options if options is not None else SolveOptions()
        if fields:
            chosen = replace(chosen, **fields)
        component = self.planners.get(planner)
        return _solve_within_budget(component, planner, task, chosen)

    def validate(self, task: Task, plan: Plan, validator: str = "sct") -> "ValidationResult":
        """Simulate ``plan`` on ``task`` and score it."""
        return self.validators.get(validator).validate(task, plan)

    def emit(self, kind: str, stage: str, message: str = "", **fields: Any) -> None:
        """Send a progress/report event to every plugin that listens."""
        from .events import Event

        self.hook.sct_on_event(event=Event(kind=kind, stage=stage, message=message, **fields))

    def progress(self, name: str, total: int | None = None, *, unit: str = "", info: str = "") -> "ProgressTask":
        """Start reporting the progress of the work called ``name`` (a ``start`` event); the
        returned task sends ``advance``, ``note`` and ``finish`` events (``sct_sdk.progress``)."""
        from .progress import ProgressTask

        self.emit("start", name, info, total=total, data={"unit": unit} if unit else {})
        return ProgressTask(self, name, total)


#: how much longer than usual ``sct_sdk.budget.backstops`` waits past the deadline in a planner
#: that names no phases of its own (one that runs a subprocess, which it must stop and clean up)
PLANNER_GRACE_S = 10.0


def _solve_within_budget(component: "Planner", name: str, task: "Task", options: "SolveOptions") -> "SearchResult":
    """Run ``component`` within the active budget (``sct solve``'s, which started before the
    parsing), narrowed to ``options``' limits, or a budget of its own started now.

    A planner without budgets of its own gets the time left as ``timeout_s``; a limit met
    anywhere inside (``sct_sdk.budget.check``, a ``MemoryError``, the backstop timer) ends as
    a ``timeout`` / ``memory-limit`` result naming the phase, also when the planner caught the
    ``LimitExceeded`` and reported something else."""
    from .budget import Budget, LimitExceeded, current, rss_mb
    from .planners import SolveStatus, limit_result

    outer = current()
    if outer is None:
        budget = Budget(options.timeout_s, options.memory_limit_mb, memory_baseline_mb=rss_mb())
    else:
        budget = outer.narrowed(options.timeout_s, options.memory_limit_mb)
        left = budget.remaining()
        if left is not None and (options.timeout_s is None or left < options.timeout_s):
            options = replace(options, timeout_s=left)
        if budget.memory_limit_mb != options.memory_limit_mb:
            options = replace(options, memory_limit_mb=budget.memory_limit_mb)
    try:
        with budget.phase("planning", grace_s=PLANNER_GRACE_S):
            result = component.solve(task, options)
    except LimitExceeded as exc:
        return limit_result(exc, name)
    if budget.stopped is not None and result.status in (SolveStatus.ERROR, SolveStatus.UNSOLVABLE):
        return limit_result(budget.stopped, name)  # the planner caught it (``except SctError``)
    return result


def _read(path: str | Path) -> str:
    from .files import read_text

    return read_text(path, errors="replace")


_default: Sct | None = None


def default_sct() -> Sct:
    """The process-wide instance the CLI uses, with every installed plugin loaded."""
    global _default
    if _default is None:
        _default = Sct()
    return _default

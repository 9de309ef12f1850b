"""Hook specifications: every extension point of sct.

Hooks are called with keyword arguments only.  ``sct_register_*`` hooks receive the ``Sct``
instance they fill (ignore it if not needed: a hookimpl may take fewer arguments) and a
``register`` callback, and call ``register`` once per component they provide.  The ``sct_parse_*``
and ``sct_write_*`` hooks are ``firstresult``: the first plugin that returns something
other than ``None`` wins, so a plugin may claim only the inputs it understands.
Each hook is documented, with an example, in ``docs/hooks.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

import pluggy

if TYPE_CHECKING:
    import click

    from .components import (
        CotWriter,
        DomainSource,
        LanguageModel,
        PerceptionBackend,
        ProblemSampler,
        RewardFunction,
        RobotBackend,
    )
    from .events import Event
    from .host import Sct
    from .model import Domain, Plan, Problem, Task
    from .planners import Planner
    from .recipes import Recipe
    from .suites import Suite
    from .tools import Tool
    from .trainers import Trainer
    from .validators import Validator

hookspec = pluggy.HookspecMarker("sct")
hookimpl = pluggy.HookimplMarker("sct")


@hookspec(historic=True)
def sct_startup(sct: "Sct") -> None:
    """Called once when an ``Sct`` instance is created (late plugins are called too)."""


@hookspec
def sct_register_domain_sources(sct: "Sct", register: "Callable[[DomainSource], None]") -> None:
    """Register domain sources (built-in domains, files, LLM domain induction)."""


@hookspec
def sct_register_problem_samplers(sct: "Sct", register: "Callable[[ProblemSampler], None]") -> None:
    """Register problem samplers."""


@hookspec
def sct_register_suites(sct: "Sct", register: "Callable[[Suite], None]") -> None:
    """Register evaluation suites (seeded task families with certified optimal plans)."""


@hookspec
def sct_register_planners(sct: "Sct", register: "Callable[[Planner], None]") -> None:
    """Register planners."""


@hookspec
def sct_register_validators(sct: "Sct", register: "Callable[[Validator], None]") -> None:
    """Register plan validators."""


@hookspec
def sct_register_cot_writers(sct: "Sct", register: "Callable[[CotWriter], None]") -> None:
    """Register chain-of-thought writers."""


@hookspec
def sct_register_reward_functions(sct: "Sct", register: "Callable[[RewardFunction], None]") -> None:
    """Register reward functions (trl's reward-function signature)."""


@hookspec
def sct_register_models(sct: "Sct", register: "Callable[[LanguageModel], None]") -> None:
    """Register language models or model providers."""


@hookspec(firstresult=True)
def sct_resolve_model(sct: "Sct", spec: str) -> "LanguageModel | None":
    """Turn a model string (``openai/gpt-4o``, a local model directory, ...) into a model."""


@hookspec
def sct_register_perception_backends(sct: "Sct", register: "Callable[[PerceptionBackend], None]") -> None:
    """Register perception backends."""


@hookspec
def sct_register_robot_backends(sct: "Sct", register: "Callable[[RobotBackend], None]") -> None:
    """Register robot (executor) backends."""


@hookspec
def sct_register_tools(sct: "Sct", register: "Callable[[Tool], None]") -> None:
    """Register tools that agents (LLM tool calling, MCP) may call."""


@hookspec
def sct_register_recipes(sct: "Sct", register: "Callable[[Recipe], None]") -> None:
    """Register training recipes (data, stages, inference method) that ``sct run`` can run."""


@hookspec
def sct_register_trainers(sct: "Sct", register: "Callable[[Trainer], None]") -> None:
    """Register trainers: one per training-stage kind (``sft``, ``rl``, ``dpo``, ...) recipes use."""


@hookspec
def sct_register_commands(cli: "click.Group") -> None:
    """Add commands to the ``sct`` command-line interface."""


@hookspec(firstresult=True)
def sct_parse_domain(text: str, filename: str) -> "Domain | None":
    """Parse a domain text; return ``None`` to leave it to another plugin."""


@hookspec(firstresult=True)
def sct_parse_problem(text: str, filename: str, domain: "Domain") -> "Problem | None":
    """Parse a problem text of ``domain``; return ``None`` to leave it to another plugin."""


@hookspec(firstresult=True)
def sct_write_domain(domain: "Domain") -> "str | None":
    """Write a domain as text (PDDL for the built-in plugin)."""


@hookspec(firstresult=True)
def sct_write_problem(problem: "Problem", domain: "Domain") -> "str | None":
    """Write a problem as text (PDDL for the built-in plugin)."""


@hookspec(firstresult=True)
def sct_parse_plan(text: str, task: "Task | None") -> "Plan | None":
    """Read a plan from text (IPC plan file, the paper's list format, ``<FINAL>`` output)."""


@hookspec
def sct_on_event(event: "Event") -> None:
    """Receive a progress or report event from a running stage."""

"""Ground actions of a plan as atom sets, and the plan's state trace when no search trace exists."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterable

from sct_sdk.errors import SctError
from sct_sdk.model import Atom, ConditionalEffect, Formula, State, Step, Task
from sct_sdk.planners import SearchTrace, TraceStep

if TYPE_CHECKING:
    from sct_sdk.grounding import CompiledTask, SuccessorGenerator


@dataclass(frozen=True)
class GroundStep:
    """A step with its schema bound to the step's arguments.

    ``pre``/``neg``/``add``/``delete`` are the schema's literals; an ADL schema also has
    precondition ``formulas`` and ``conditional`` effects (bound to the step's arguments, their
    own variables free).  :meth:`applicable`, :meth:`unsatisfied` and :meth:`apply` are the
    STRIPS semantics of the literals alone: for a step that is not :attr:`is_strips` (or a
    domain with derived predicates) use :class:`~sct_cot.dynamics.Dynamics`.
    """

    step: Step
    pre: tuple[Atom, ...]  # positive preconditions, schema order
    neg: tuple[Atom, ...]  # negative preconditions
    add: tuple[Atom, ...]
    delete: tuple[Atom, ...]
    #: (ADL) the precondition's conjuncts that are not literals, ground in the step's arguments.
    formulas: tuple[Formula, ...] = ()
    #: (ADL) the schema's conditional effects with the step's arguments bound.
    conditional: tuple[ConditionalEffect, ...] = ()

    @property
    def is_strips(self) -> bool:
        return not (self.formulas or self.conditional)

    def applicable(self, state: State) -> bool:
        return all(a in state for a in self.pre) and not any(a in state for a in self.neg)

    def unsatisfied(self, state: State) -> list[tuple[Atom, bool]]:
        """The precondition literals that fail in ``state``, as ``(atom, negated)``."""
        return [(a, False) for a in self.pre if a not in state] + [(a, True) for a in self.neg if a in state]

    def apply(self, state: State) -> State:
        """PDDL semantics: delete first, then add."""
        return (state - frozenset(self.delete)) | frozenset(self.add)


def same_step(a: Step, b: Step) -> bool:
    """True when two steps name the same ground action (PDDL names are case-insensitive)."""
    return a.name.lower() == b.name.lower() and tuple(x.lower() for x in a.args) == tuple(x.lower() for x in b.args)


def ground(task: Task, step: Step) -> GroundStep:
    """Bind the schema ``step`` names to its arguments (names compare case-insensitively)."""
    schema = task.domain.actions.get(step.name) or task.domain.actions.get(step.name.lower())
    if schema is None:
        raise SctError(f"{step}: the domain has no action '{step.name}'")
    if len(step.args) != schema.arity:
        raise SctError(f"{step}: action '{schema.name}' takes {schema.arity} argument(s)")
    args = tuple(a.lower() for a in step.args)
    binding = {p.name: a for p, a in zip(schema.parameters, args)}
    bind = lambda atoms: tuple(dict.fromkeys(a.substitute(binding) for a in atoms))  # noqa: E731
    formulas = conditional = ()
    if not schema.is_strips:
        from .formulas import bind_effect, substitute

        formulas = tuple(substitute(f, binding) for f in schema.precondition.formulas)
        conditional = tuple(bind_effect(e, binding) for e in schema.conditional)
    return GroundStep(
        Step(schema.name, args), bind(schema.precondition.positive), bind(schema.precondition.negative),
        bind(schema.add), bind(schema.delete), formulas, conditional,
    )


def plan_trace(compiled: CompiledTask, plan: Iterable[Step],
               successors: SuccessorGenerator | None = None) -> SearchTrace:
    """The states ``plan`` visits from ``compiled.init`` (``compiled`` is a ``compile_task``
    result) and, per state, the other applicable actions (no search: no heuristic values, no
    dead ends).  ``successors`` is ``compiled``'s generator when the caller keeps one."""
    from sct_sdk.grounding import SuccessorGenerator

    successors = successors or SuccessorGenerator(compiled)
    state, out = compiled.init, []
    for index, step in enumerate(plan):
        op = compiled.operator(step)
        if op is None or not compiled.applicable(op, state):
            raise SctError(f"step {index + 1} {step} of the plan is not applicable")
        others = tuple(compiled.steps[o] for o in successors.applicable(state) if o != op)
        out.append(TraceStep(compiled.to_state(state), step, others))
        state = compiled.apply(op, state)
    return SearchTrace(tuple(out), compiled.to_state(state))

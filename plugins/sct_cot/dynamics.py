"""How the steps of a plan change states, for the CoT writers: STRIPS by the schemas' literals,
ADL through the grounded task (conditional effects as they fire in the state, derived atoms
recomputed after every step).

The writers' states are atom sets: the fluents and static facts of the problem and, in a
domain with ``(:derived ...)`` rules, the derived atoms that hold (the domain's own derived
predicates only: the grounder's generated ones, named ``@...``, are never part of a state a
writer sees).
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError
from sct_sdk.formulas import ObjectIndex
from sct_sdk.model import And, Atom, Formula, State, Task

from .actions import GroundStep
from .formulas import bind_condition, failing, holds, supports

if TYPE_CHECKING:
    from sct_sdk.grounding import CompiledTask


class Dynamics:
    """The transition function of one task on atom-set states (see the module docstring)."""

    def __init__(self, task: Task):
        self.task = task
        #: True when every step acts by its literals alone (no ADL in the domain).
        self.strips = not task.domain.adl_features
        self.derived_predicates = task.domain.derived
        self.objects_of = ObjectIndex.of(task)
        self._bits: dict[State, int] = {}
        self._states: dict[int, State] = {}

    # --- the grounded task (ADL) ----------------------------------------------------------------
    @cached_property
    def compiled(self) -> CompiledTask:
        from sct_sdk.grounding import compile_task

        return compile_task(self.task)

    @cached_property
    def _operators(self) -> dict[tuple, int]:
        return {_key(step.name, step.args): op for op, step in enumerate(self.compiled.steps)}

    def _op(self, step: GroundStep) -> int | None:
        return self._operators.get(_key(step.step.name, step.step.args))

    def bits(self, state: State) -> int:
        """``state`` as a bitset of the grounded task."""
        found = self._bits.get(state)
        if found is None:
            found = self._bits[state] = self.compiled.from_atoms(state)
            self._states.setdefault(found, state)
        return found

    def state(self, bits: int) -> State:
        """A bitset of the grounded task as a state (derived atoms of the domain included)."""
        found = self._states.get(bits)
        if found is None:
            compiled = self.compiled
            derived = frozenset(a for a in compiled.derived_atoms(bits) if a.predicate in self.derived_predicates)
            found = self._states[bits] = compiled.to_state(bits) | derived
            self._bits.setdefault(found, bits)
        return found

    # --- transitions -------------------------------------------------------------------------------
    def initial(self) -> State:
        """The initial state."""
        if self.strips:
            return frozenset(self.task.problem.init)
        return self.state(self.compiled.init)

    def unsatisfied(self, step: GroundStep, state: State) -> list[tuple[Formula, bool]]:
        """The precondition conjuncts of ``step`` that fail in ``state``, as ``(conjunct, negated)``:
        a literal's atom with ``negated`` for a negative precondition that holds; an ADL formula
        that does not hold with ``negated`` false."""
        if self.strips:
            return step.unsatisfied(state)
        op = self._op(step)
        if op is not None and self.compiled.applicable(op, self.bits(state)):
            return []
        out: list[tuple[Formula, bool]] = list(step.unsatisfied(state))
        out += [(f, False) for f in step.formulas if not holds(f, state, self.objects_of)]
        if not out:  # an (in)equality, or a step no state reachable from the initial one allows
            out = [(f, False) for f in self._precondition_failures(step, state)]
        return out or [(And(tuple(self._precondition(step).conjuncts())), False)]

    def _precondition(self, step: GroundStep):
        schema = self.task.domain.actions[step.step.name]
        return bind_condition(schema.precondition, dict(zip((p.name for p in schema.parameters), step.step.args)))

    def _precondition_failures(self, step: GroundStep, state: State) -> list[Formula]:
        return failing(self._precondition(step), state, self.objects_of)

    def fired(self, step: GroundStep, state: State) -> tuple[tuple[Atom, ...], tuple[Atom, ...]]:
        """What ``step`` adds and deletes when applied in ``state``: its plain effects and the
        conditional effects whose condition holds there (an atom both added and deleted is
        added).  In the schema's order, then the conditional effects' atoms in sorted order."""
        if self.strips:
            return step.add, step.delete
        op = self._require(step, state)
        add_mask, delete_mask = self.compiled.fired(op, self.bits(state))
        fluents = self.compiled.fluents
        return _ordered(fluents(add_mask), step.add), _ordered(fluents(delete_mask), step.delete)

    def apply(self, step: GroundStep, state: State) -> State:
        """The state after ``step`` (which must be applicable in ``state``)."""
        if self.strips:
            return step.apply(state)
        op = self._require(step, state)
        return self.state(self.compiled.apply(op, self.bits(state)))

    def _require(self, step: GroundStep, state: State) -> int:
        op = self._op(step)
        if op is None:
            raise SctError(f"{step.step} is not applicable in any state reachable from the initial state")
        return op

    # --- conditions ----------------------------------------------------------------------------------
    def holds(self, formula: Formula, state: State) -> bool:
        return holds(formula, state, self.objects_of)

    def supports(self, formula: Formula, state: State) -> tuple[list[Atom], list[Atom]]:
        """The atoms a ground formula relies on in ``state`` (true ones, false ones)."""
        return supports(formula, state, self.objects_of)

    def goal_failures(self, state: State) -> list[Formula]:
        """The goal's conjuncts that do not hold in ``state``: atoms for positive literals,
        ``(not atom)`` for negative ones, formulas as they are."""
        return failing(self.task.problem.goal, state, self.objects_of)

    def derived(self, state: State) -> State:
        """The derived atoms of ``state``."""
        if not self.derived_predicates:
            return frozenset()
        return frozenset(a for a in state if a.predicate in self.derived_predicates)


def _key(name: str, args) -> tuple:
    return (name.lower(), *(a.lower() for a in args))


def _ordered(atoms: frozenset[Atom], schema_order: tuple[Atom, ...]) -> tuple[Atom, ...]:
    first = tuple(a for a in schema_order if a in atoms)
    return first + tuple(sorted(atoms.difference(first)))

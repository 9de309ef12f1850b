"""Hook implementations of the sct_validator plugin: the built-in validator ``sct``."""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING

from sct_sdk import hookimpl

if TYPE_CHECKING:  # the validator itself imports on first use: loading the plugin stays cheap
    from sct_sdk.model import Plan, Task
    from sct_sdk.validators import ValidationResult

    from .validator import ForcedReplay, PlanValidator


class SctValidator:
    """The built-in validator; compiles each task once and reuses it while the task lives."""

    name = "sct"

    def __init__(self) -> None:
        self._compiled: dict[int, tuple[weakref.ref, PlanValidator]] = {}

    def for_task(self, task: Task) -> PlanValidator:
        """The compiled validator of ``task`` (built on first use)."""
        key = id(task)
        entry = self._compiled.get(key)
        if entry is not None and entry[0]() is task:
            return entry[1]
        from .validator import PlanValidator

        validator = PlanValidator(task)
        try:
            ref = weakref.ref(task, lambda dead, key=key: self._forget(key, dead))
        except TypeError:  # a task type without weak references: compile per call
            return validator
        self._compiled[key] = (ref, validator)
        return validator

    def _forget(self, key: int, dead: weakref.ref) -> None:
        if self._compiled.get(key, (None,))[0] is dead:  # not an entry of a newer task with the same id
            del self._compiled[key]

    def validate(self, task: Task, plan: Plan) -> ValidationResult:
        return self.for_task(task).validate(plan)

    def replay(self, task: Task, plan: Plan) -> ForcedReplay:
        """``plan`` executed past its failing steps (see :meth:`PlanValidator.replay`)."""
        return self.for_task(task).replay(plan)


@hookimpl
def sct_register_validators(register):
    register(SctValidator())

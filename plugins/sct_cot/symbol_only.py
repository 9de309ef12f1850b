"""The ``symbol-only`` CoT writer for the paper's SCT_Symbol ablation: the raw state/action
trace in list format, with no language."""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.model import Plan, Task
from sct_sdk.planners import SearchTrace
from sct_sdk.listformat import format_plan, format_state, format_step
from sct_sdk.prompts import task_names

from .story import PlanStory


@dataclass(frozen=True)
class SymbolOnlyCotWriter:
    """``Static: [...]`` (facts no action changes, once), ``State 0: [...]``, ``Action 1: [...]``,
    ..., ``Final state: [...]``, then ``<FINAL>``; states list the changeable atoms, objects
    written as in the prompt (the paper's integers where they are unambiguous)."""

    name: str = "symbol-only"

    def write(self, task: Task, plan: Plan, trace: SearchTrace | None = None) -> str:
        story = PlanStory.of(task, plan, trace)
        names = task_names(task)
        lines = [f"Static: {format_state(story.static_facts, names)}"] if story.static_facts else []
        for t, step in enumerate(story.steps):
            lines.append(f"State {t}: {format_state(story.fluents(story.states[t]), names)}")
            lines.append(f"Action {t + 1}: {format_step(step.step, names)}")
        lines.append(f"Final state: {format_state(story.fluents(story.states[-1]), names)}")
        return "\n".join(lines) + f"\n\n<FINAL>{format_plan(plan, names)}</FINAL>"

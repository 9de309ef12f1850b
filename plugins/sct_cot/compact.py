"""The ``compact`` CoT writer: the four aspects of the symbolic CoT (state, action, effect, goal
distance) in a few list-format tokens per step, for models built from scratch.

One line per step::

    3 goals left; [unstack, 3, 2, 0] needs [[above, 3, 2], [hand_free, 0], [top, 3]] adds [[holding, 3, 0], [top, 2]] deletes [[above, 3, 2], [hand_free, 0]]

then ``0 goals left`` and ``<FINAL>plan</FINAL>``.  *State*: the facts the action needs, as they
hold before it (less type-like facts, as in the ``compact`` prompt); *action*; *effect*: what it
adds and deletes (ADL: as its conditional effects fired); *goal distance*: the goal facts (and
goal formulas) not yet true.  Objects are written as in the
prompt (the paper's integers where they are unambiguous).
"""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.listformat import format_formula, format_plan, format_state, format_step
from sct_sdk.model import Plan, State, Task
from sct_sdk.planners import SearchTrace
from sct_sdk.prompts import task_names

from .story import PlanStory


@dataclass(frozen=True)
class CompactCotWriter:
    """Writes the compact four-aspect CoT (module docstring) for a valid plan."""

    name: str = "compact"

    def write(self, task: Task, plan: Plan, trace: SearchTrace | None = None) -> str:
        story = PlanStory.of(task, plan, trace)
        names = task_names(task)
        goal = task.problem.goal
        left = (lambda state: _left(goal.positive, goal.negative, state)) if story.is_strips else story.goals_left
        lines = []
        for t, step in enumerate(story.steps):
            needs = [a for a in step.pre if a.predicate in story.fluent_predicates or len(a.args) != 1]
            needs_text = format_state(needs, names)
            if step.formulas:  # ADL: the formula conjuncts after the atoms
                needs_text = needs_text[:-1] + (", " if needs else "") + ", ".join(
                    format_formula(f, names) for f in step.formulas) + "]"
            add, delete = story.effects_of(t)  # ADL: the conditional effects that fired
            lines.append(f"{left(story.states[t])} goals left; "
                         f"{format_step(step.step, names)} needs {needs_text} "
                         f"adds {format_state(add, names)} deletes {format_state(delete, names)}")
        lines.append(f"{left(story.states[-1])} goals left")
        return "\n".join(lines) + f"\n<FINAL>{format_plan(plan, names)}</FINAL>"


def _left(positive, negative, state: State) -> int:
    """How many goal literals ``state`` does not satisfy."""
    return sum(1 for a in positive if a not in state) + sum(1 for a in negative if a in state)

"""The ``symbolic`` CoT writer: the paper's four aspects written from the plan and search trace,
with no language model.

Per step: plan explanation (the goal literals and later steps the step serves, by causal
links), state-transition checking (preconditions, effects, new state), alternative
exploration (other applicable actions and the concrete reason each was not taken) and
failure backtracking (the search's dead ends at that decision, else a violation an
alternative would cause, traced back to the decision).  Ends with ``<FINAL>plan</FINAL>``.
"""

from __future__ import annotations

from dataclasses import dataclass

from sct_sdk.model import Atom, Plan, Task
from sct_sdk.planners import SearchTrace
from sct_sdk.listformat import format_condition, format_plan, format_state, format_step

from .actions import ground
from .alternatives import Verdict, VerdictKind, judge
from .phrasing import Phrasebook, problem_rng
from .story import PlanStory
from .text import atoms, join

#: alternatives named in the list of applicable actions before the rest is counted.
LISTED_ALTERNATIVES = 10


@dataclass(frozen=True)
class SymbolicCotWriter:
    """Deterministic per (problem, plan, ``seed``); phrasings vary between problems."""

    name: str = "symbolic"
    seed: int = 0
    #: alternatives reasoned about per step (chosen at random among the applicable ones).
    max_alternatives: int = 3
    #: dead ends of the search described per step.
    max_dead_ends: int = 2
    #: write the full state after each step.
    show_states: bool = True

    def write(self, task: Task, plan: Plan, trace: SearchTrace | None = None) -> str:
        story = PlanStory.of(task, plan, trace)
        book = Phrasebook(problem_rng(task, self.seed, format_plan(plan)))
        parts = [self._overview(story, book)]
        for t in range(len(story.steps)):
            parts.append(self._step(story, t, book))
        parts.append(self._conclusion(story, book))
        return "\n\n".join(p for p in parts if p) + f"\n\n<FINAL>{format_plan(plan)}</FINAL>"

    # --- sections ------------------------------------------------------------------------
    def _overview(self, story: PlanStory, book: Phrasebook) -> str:
        goal, init = story.goal, story.states[0]
        holding, missing = story.goal_items(init)
        lines = [f"Initial state: {format_state(story.fluents(init))}."]
        if story.static_facts:
            lines.append(book.say("statics", atoms=atoms(sorted(story.static_facts))))
        lines.append(book.say("goal_intro", goal=format_condition(goal)))
        if missing and holding:
            lines.append(book.say("goal_some_hold", holding=atoms(holding), missing=atoms(missing)))
        elif missing:
            lines.append(book.say("goal_none_hold"))
        else:
            lines.append(book.say("goal_all_hold"))
        milestones = [book.phrase("milestone_negative" if k.negated else "milestone", atom=atoms([k.atom]),
                                  step=k.producer + 1)
                      for k in story.links if k.consumer is None]
        summary = (join(milestones) + ".") if milestones else ""
        n = len(story.steps)
        lines.append(book.say("plan_intro", n=n, steps=_plural(n, "step"), actions=_plural(n, "action"),
                              milestones=summary).strip())
        return " ".join(lines)

    def _step(self, story: PlanStory, t: int, book: Phrasebook) -> str:
        step = story.steps[t]
        lines = [book.say("step_head", step=t + 1, action=format_step(step.step))]
        lines += self._explanation(story, t, book)
        lines += self._check(story, t, book)
        alternatives, verdicts = self._alternatives(story, t, book)
        lines += alternatives
        lines += self._backtracking(story, t, verdicts, book)
        return "\n".join(lines)

    def _explanation(self, story: PlanStory, t: int, book: Phrasebook) -> list[str]:
        loop = story.loop_of(t)
        out = [book.say("why_loop", first=loop[0] + 1, last=loop[1] + 1)] if loop else self._links(story, t, book)
        before, after = story.heuristic(t), story.heuristic(t + 1)
        if before is not None and after is not None:
            kind = "heuristic" if after < before else "heuristic_plateau" if after == before else "heuristic_rise"
            out.append(book.say(kind, before=_number(before), after=_number(after)))
        return out

    def _links(self, story: PlanStory, t: int, book: Phrasebook) -> list[str]:
        """The goal literals and later steps that step ``t`` serves."""
        links = [k for k in story.links if k.producer == t]
        goal_atoms = [k.atom for k in links if k.consumer is None and not k.negated]
        out = [book.say("why_goal", atoms=atoms(goal_atoms))] if goal_atoms else []
        for k in links:
            if k.consumer is None:
                if k.negated:
                    out.append(book.say("why_goal_negative", atom=atoms([k.atom])))
                continue
            kind = "why_clears" if k.negated else "why_enables"
            out.append(book.say(kind, atom=atoms([k.atom]), step=k.consumer + 1,
                                action=format_step(story.steps[k.consumer].step)))
        return out or [book.say("why_nothing")]

    def _check(self, story: PlanStory, t: int, book: Phrasebook) -> list[str]:
        step = story.steps[t]
        out = [book.say("check_pre", atoms=atoms(step.pre)) if step.pre else book.say("check_pre_none")]
        if step.neg:
            out.append(book.say("check_neg", atoms=atoms(step.neg)))
        if step.formulas:
            out.append(book.say("check_formulas", formulas=atoms(step.formulas)))
        add, delete = story.effects_of(t)
        out.append(book.say("effects_conditional" if step.conditional else "effects", add=atoms(add), delete=atoms(delete)))
        gained, lost = story.derived_changes(t) if story.task.domain.axioms else ([], [])
        changes = [f"{atoms(gained)} now {_verb(gained, 'holds', 'hold')}"] if gained else []
        changes += [f"{atoms(lost)} no longer {_verb(lost, 'holds', 'hold')}"] if lost else []
        if changes:
            out.append(book.say("derived_changes", changes=join(changes)))
        if self.show_states:
            out.append(book.say("new_state", state=format_state(story.fluents(story.states[t + 1]))))
        return out

    def _alternatives(self, story: PlanStory, t: int, book: Phrasebook) -> tuple[list[str], list[Verdict]]:
        """The lines on the other applicable actions, and the verdicts on those reasoned about."""
        others = [ground(story.task, s) for s in story.trace.steps[t].alternatives]
        if not others:
            return [book.say("alternatives_none")], []
        names = [format_step(o.step) for o in others[:LISTED_ALTERNATIVES]]
        if len(others) > LISTED_ALTERNATIVES:
            names.append(f"{len(others) - LISTED_ALTERNATIVES} more")
        chosen = sorted(book.rng.sample(range(len(others)), min(self.max_alternatives, len(others))))
        verdicts = [judge(others[i], t, story.steps, story.states, story.goal, story.dynamics) for i in chosen]
        lines = [book.say("alternatives_intro", actions=join(names))]
        lines += ["- " + _verdict_text(v, story, book) for v in verdicts]
        return lines, verdicts

    def _backtracking(self, story: PlanStory, t: int, verdicts: list[Verdict], book: Phrasebook) -> list[str]:
        chosen = format_step(story.steps[t].step)
        dead_ends = story.dead_ends_at(t)
        if dead_ends:
            here = story.basic(story.states[t])  # a trace's states have no derived atoms
            out = [book.say("dead_end", action=format_step(d.action), gained=atoms(sorted(d.state - here)),
                            lost=atoms(sorted(here - d.state)), reason=d.reason, step=t + 1, chosen=chosen)
                   for d in dead_ends[: self.max_dead_ends]]
            more = len(dead_ends) - self.max_dead_ends
            if more > 0:
                out.append(f"({more} more {_plural(more, 'dead end')} met at this decision.)")
            return out
        breaking = [v for v in verdicts if v.kind is VerdictKind.BREAKS and _caused(v, story, t)]
        if not breaking or story.loop_of(t):  # no "right choice" to defend inside a detour
            return []
        # a violation further down the plan shows the trace-back best
        breaking = max(breaking, key=lambda v: v.step)
        return [book.say("counterfactual", action=format_step(breaking.action.step), blocked_step=breaking.step + 1,
                         blocked=format_step(story.steps[breaking.step].step), atoms=atoms(breaking.atoms),
                         effect="adds" if breaking.negated else "deletes", step=t + 1, chosen=chosen)]

    def _conclusion(self, story: PlanStory, book: Phrasebook) -> str:
        n = len(story.steps)
        lines = [book.say("goal_reached", n=n, goal=format_condition(story.goal)) if n else book.say("nothing_to_do")]
        dead_ends = len(story.trace.dead_ends)
        if dead_ends:
            lines.append(book.say("dead_end_summary", n=dead_ends, branches=_plural(dead_ends, "branch", "branches")))
        return " ".join(lines)


def _verdict_text(verdict: Verdict, story: PlanStory, book: Phrasebook) -> str:
    action = format_step(verdict.action.step)
    kind = verdict.kind
    if kind is VerdictKind.REVERSES:
        text = book.say("alt_reverses", action=action, step=verdict.step + 1,
                        previous=format_step(story.steps[verdict.step].step))
    elif kind is VerdictKind.BREAKS:
        text = book.say("alt_breaks_negative" if verdict.negated else "alt_breaks", action=action,
                        step=verdict.step + 1, blocked=format_step(story.steps[verdict.step].step),
                        atoms=atoms(verdict.atoms))
    elif kind is VerdictKind.MISSES_GOAL:
        text = book.say("alt_misses_goal", action=action, atoms=atoms(verdict.atoms))
    else:
        kind_phrase = "alt_undoes_goal" if kind is VerdictKind.UNDOES_GOAL else "alt_redundant"
        text = book.say(kind_phrase, action=action, atoms=atoms(verdict.atoms))
    if verdict.later_in_plan is not None and kind is not VerdictKind.REVERSES:
        text += " " + book.say("alt_premature", action=action, step=verdict.later_in_plan + 1)
    return text


def _caused(verdict: Verdict, story: PlanStory, t: int) -> bool:
    """True when the atoms a broken step misses are effects of the alternative itself (it deletes
    what is missing, or adds what is forbidden), so the counterfactual can blame it; always so in
    STRIPS, not when a later conditional effect or a derived atom or formula is what changed."""
    if story.is_strips:
        return True
    add, delete = story.effects_of_alternative(verdict.action, t)
    pool = add if verdict.negated else delete
    return all(isinstance(a, Atom) and a in pool for a in verdict.atoms)


def _verb(items: list, singular: str, plural: str) -> str:
    return singular if len(items) == 1 else plural


def _plural(n: int, word: str, plural: str | None = None) -> str:
    return word if n == 1 else (plural or word + "s")


def _number(value: float) -> str:
    return str(int(value)) if float(value).is_integer() else f"{value:g}"

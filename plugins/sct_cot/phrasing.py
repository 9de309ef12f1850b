"""Sentence templates in several phrasings, chosen by a random generator seeded per problem."""

from __future__ import annotations

import hashlib
import random

from sct_sdk.model import Task

#: sentence kind -> phrasings; fields are filled with ``str.format``.
PHRASES: dict[str, tuple[str, ...]] = {
    "statics": (
        "Static facts, which no action changes, hold throughout and are left out of the states below: {atoms}.",
        "These facts never change and are omitted from the states below: {atoms}.",
        "The static facts {atoms} stay true in every state; the states below list only what can change.",
    ),
    "goal_intro": (
        "The goal requires {goal}.",
        "We must reach a state in which {goal} hold.",
        "The target state has to satisfy {goal}.",
    ),
    "goal_none_hold": (
        "None of these literals holds in the initial state.",
        "Initially, none of the goal literals is satisfied.",
        "No goal literal is true yet in the initial state.",
    ),
    "goal_some_hold": (
        "Of these, already true: {holding}; still to be achieved: {missing}.",
        "Satisfied initially: {holding}. Still missing: {missing}.",
        "Already true from the start: {holding}; the plan must still establish {missing}.",
    ),
    "goal_all_hold": (
        "All of them already hold in the initial state.",
        "The initial state satisfies every goal literal already.",
        "Every goal literal is true from the start.",
    ),
    "plan_intro": (
        "The plan has {n} {steps}. {milestones}",
        "A plan of {n} {steps} reaches the goal. {milestones}",
        "We need {n} {actions}. {milestones}",
    ),
    "milestone": (
        "{atom} is achieved at step {step}",
        "step {step} establishes {atom}",
        "{atom} becomes true at step {step}",
    ),
    "milestone_negative": (
        "{atom} is made false at step {step}",
        "step {step} removes {atom}",
        "{atom} becomes false at step {step}",
    ),
    "step_head": (
        "Step {step}: {action}.",
        "Step {step} -> {action}.",
        "Next, step {step}: we take {action}.",
    ),
    "why_goal": (
        "It achieves the goal {atoms}.",
        "This directly establishes the goal {atoms}.",
        "It makes the goal {atoms} true.",
    ),
    "why_enables": (
        "It makes {atom} true, which step {step} {action} needs.",
        "It provides {atom}, a precondition of step {step} {action}.",
        "It establishes {atom} so that step {step} {action} becomes possible.",
    ),
    "why_clears": (
        "It makes {atom} false, as step {step} {action} requires.",
        "It removes {atom}, which must not hold for step {step} {action}.",
        "It falsifies {atom}, a negative precondition of step {step} {action}.",
    ),
    "why_goal_negative": (
        "It makes {atom} false, as the goal requires.",
        "It removes {atom}, which the goal forbids.",
        "It falsifies {atom}, as the goal demands.",
    ),
    "why_nothing": (
        "None of its effects is used later or by the goal: this step is a detour of the plan.",
        "Its effects serve neither a later step nor the goal; the plan would also work without this detour.",
        "No later step or goal literal relies on its effects, so it only lengthens the plan.",
    ),
    "why_loop": (
        "Steps {first} to {last} form a detour: after step {last} the state is again the one before step "
        "{first}, so these steps could be left out.",
        "This step is part of a loop (steps {first}-{last}) that ends in the same state it started from; the "
        "plan would be shorter without it.",
        "Steps {first} through {last} return to the state before step {first}: a detour that achieves nothing.",
    ),
    "heuristic": (
        "The search's heuristic estimate goes from {before} to {after}.",
        "The heuristic value changes from {before} to {after} with this step.",
        "In the search, the estimated distance to the goal moves from {before} to {after}.",
    ),
    "heuristic_plateau": (
        "The search's heuristic estimate stays at {before}: a plateau the search crosses.",
        "The heuristic value stays {before}; this step prepares what the estimate does not yet reward.",
        "On a heuristic plateau ({before}), the search keeps going with this step.",
    ),
    "heuristic_rise": (
        "The heuristic estimate rises from {before} to {after}: a temporary setback the goal requires.",
        "The heuristic value worsens from {before} to {after}, a detour that is needed to continue.",
        "The estimated distance grows from {before} to {after}; the search accepts it to get past an obstacle.",
    ),
    "check_pre": (
        "Check: every precondition holds in the current state: {atoms}.",
        "Check: the preconditions are satisfied now: {atoms}.",
        "Check: the action is applicable, since the current state contains {atoms}.",
    ),
    "check_pre_none": (
        "Check: it has no preconditions, so it is applicable.",
        "Check: nothing is required for this action; it is applicable.",
        "Check: the action has no preconditions.",
    ),
    "check_neg": (
        "The negative preconditions hold too: {atoms} must be false and are.",
        "Also, as required, none of {atoms} holds.",
        "The negative preconditions are met: none of {atoms} is true.",
    ),
    "check_formulas": (
        "The other conditions hold as well: {formulas}.",
        "Its remaining preconditions are satisfied too: {formulas}.",
        "The conditions {formulas} are also met in the current state.",
    ),
    "effects_conditional": (
        "Effects in this state, conditional ones included: it adds {add} and deletes {delete}.",
        "With the conditional effects that apply here, it adds {add} and removes {delete}.",
        "Applying it here (its conditional effects as they fire in this state) adds {add}; it deletes {delete}.",
    ),
    "derived_changes": (
        "As a consequence, {changes}.",
        "The derived facts follow: {changes}.",
        "In consequence, {changes}.",
    ),
    "effects": (
        "Effects: it adds {add} and deletes {delete}.",
        "It adds {add} and removes {delete}.",
        "Applying it adds {add}; it deletes {delete}.",
    ),
    "new_state": (
        "New state: {state}.",
        "The state is now {state}.",
        "Resulting state: {state}.",
    ),
    "alternatives_none": (
        "No other action is applicable here, so this step is forced.",
        "It is the only applicable action in this state.",
        "There is no alternative: no other action applies here.",
    ),
    "alternatives_intro": (
        "Other applicable actions: {actions}.",
        "Alternatives at this point: {actions}.",
        "We could also apply {actions}.",
    ),
    "alt_reverses": (
        "{action} would only undo step {step} {previous} and return to the previous state.",
        "{action} just reverses step {step} {previous}, which makes no progress.",
        "{action} cancels step {step} {previous}, going back to where we were.",
    ),
    "alt_undoes_goal": (
        "{action} would delete {atoms}, a goal literal that already holds.",
        "{action} destroys the achieved goal {atoms}.",
        "{action} undoes progress: it falsifies the goal {atoms}.",
    ),
    "alt_breaks": (
        "{action} would block the plan: step {step} {blocked} then fails, since it needs {atoms}.",
        "{action} breaks the plan, since it leaves {atoms} false, which step {step} {blocked} needs.",
        "after {action}, step {step} {blocked} is not applicable: {atoms} would be missing.",
    ),
    "alt_breaks_negative": (
        "{action} would block the plan: step {step} {blocked} then fails because {atoms} would hold.",
        "{action} breaks the plan, since it makes {atoms} true, which step {step} {blocked} forbids.",
        "after {action}, step {step} {blocked} is not applicable: {atoms} would be true.",
    ),
    "alt_redundant": (
        "{action} is not needed: what it adds, {atoms}, serves no later step or goal, so it only lengthens the plan.",
        "{action} makes no progress: the plan never uses {atoms} toward the goal.",
        "{action} does not lead toward the goal; {atoms} would be wasted effort.",
    ),
    "alt_misses_goal": (
        "{action} would let the rest of the plan run but end short of the goal: {atoms} would not hold.",
        "after {action}, the plan still executes, yet the goal {atoms} is not reached at the end.",
        "{action} changes what the later steps achieve: the plan would finish without {atoms}.",
    ),
    "alt_premature": (
        "The plan does take {action} later, at step {step}, once the preparation is done.",
        "{action} belongs to the plan only at step {step}; it is premature now.",
        "{action} comes later in the plan (step {step}), not yet.",
    ),
    "dead_end": (
        "Backtracking: the search also tried {action} at this point and reached a state in which {gained} had "
        "become true and {lost} false, a dead end ({reason}). The failure traces back to this decision, so the "
        "search returned to the state before step {step} and chose {chosen}.",
        "Backtracking: from this state the search explored {action}; it led to a state with {gained} gained and "
        "{lost} lost, where it got stuck ({reason}). It backed up to the decision at step {step} and took "
        "{chosen} instead.",
        "Backtracking: {action} was tried here first and ended in a dead end ({reason}) after {gained} became "
        "true and {lost} false; the search went back to step {step}'s decision and selected {chosen}.",
    ),
    "counterfactual": (
        "Backtracking: suppose we took {action} here. Then step {blocked_step} {blocked} would fail, since "
        "{atoms} would not hold as it requires; {action} {effect} it. Tracing this violation back leads to the "
        "decision at step {step}, so we keep {chosen}.",
        "Backtracking: if {action} were chosen now, step {blocked_step} {blocked} would violate its "
        "precondition {atoms}, because {action} {effect} it. The failure goes back to step {step}, where "
        "{chosen} is the right choice.",
        "Backtracking: trying {action} here leads to a failure at step {blocked_step}: {blocked} requires "
        "{atoms}, which {action} {effect}. Returning to the decision at step {step}, we choose {chosen}.",
    ),
    "nothing_to_do": (
        "No action is needed: the goal holds from the start.",
        "The empty plan is the solution, since the goal is already satisfied.",
        "Nothing has to be done; the goal is reached in the initial state.",
    ),
    "dead_end_summary": (
        "During search, {n} {branches} ended in dead ends before this plan was found.",
        "The search abandoned {n} dead-end {branches} on its way to this plan.",
        "Dead ends met and backtracked during the search: {n}.",
    ),
    "goal_reached": (
        "After step {n}, the goal {goal} holds. The plan is complete.",
        "All goal literals {goal} are satisfied after step {n}, so the plan is finished.",
        "With step {n} done, {goal} all hold: the goal is reached.",
    ),
}


def problem_rng(task: Task, seed: int, salt: str = "") -> random.Random:
    """A generator keyed on the problem (domain, objects, init, goal) and ``seed``."""
    problem = task.problem
    key = "\n".join((
        task.domain.name, problem.name, str(sorted(problem.objects.items())),
        str(sorted(problem.init)), _goal_key(problem.goal), str(seed), salt,
    ))
    return random.Random(int.from_bytes(hashlib.sha256(key.encode()).digest()[:8], "big"))


def _goal_key(goal) -> str:
    """The goal as the generator's key names it: the text a goal had before conditions gained
    ``formulas`` (so STRIPS problems keep their phrasings), the full text for an ADL goal."""
    if goal.formulas:
        return str(goal)
    return (f"Condition(positive={goal.positive!r}, negative={goal.negative!r}, equal={goal.equal!r}, "
            f"not_equal={goal.not_equal!r})")


class Phrasebook:
    """Picks one phrasing per sentence with a seeded generator."""

    def __init__(self, rng: random.Random, phrases: dict[str, tuple[str, ...]] = PHRASES):
        self.rng = rng
        self.phrases = phrases

    def phrase(self, kind: str, **fields: object) -> str:
        """One phrasing of ``kind``, filled in, as a sentence fragment."""
        return self.rng.choice(self.phrases[kind]).format(**fields)

    def say(self, kind: str, **fields: object) -> str:
        """One phrasing of ``kind`` as a sentence (capitalised)."""
        text = self.phrase(kind, **fields)
        return text[0].upper() + text[1:]

"""The domain-generation and domain-fixing prompts (paper, App. "LLM-based Domain Generation").

``FEEDBACK_TEMPLATE`` is the paper's "Prompt for Domain Error Fixing" box verbatim, rendered
as ``sct_sdk.prompts`` renders the paper's boxes (``\\#\\#\\#`` is ``###``, ``\\textbf{x}`` is
``**x**``, ``\\medskip`` ends a paragraph; ``{Current domain}`` is ``$domain`` and so on).
The box asks for no output form, so ``FEEDBACK_OUTPUT`` (written here, not the paper's) is
appended: it asks for the whole corrected domain.

The paper prints no prompt for the initial generation (it follows Huang et al. 2025), so
``GENERATION_TEMPLATE`` is written here, in the style of the paper's boxes: the task
description, the observed predicates and objects, the demonstrations in the paper's list
format, and what to produce: predicates, then actions, then the PDDL domain.
"""

from __future__ import annotations

from string import Template

from sct_sdk.listformat import format_state, format_step

from .demos import InductionInput

#: The paper's "Prompt for Domain Error Fixing" (its wording, spacing and typos kept).
FEEDBACK_TEMPLATE = Template(
    "### **Role** ###\n"
    "You are an expert in AI Planning (PDDL) and robotics task modeling. Your task is to fix mistakes of a PDDL "
    "planning domain.\n\n"
    "### **PDDL Domain** ###\n"
    "The current domain is:$domain\n\n"
    "### **Problem** ###\n"
    "The planning problem is: $problem\n\n"
    "### **Error** ###\n"
    "An error occurred during solving planning problem, the returned error is:$error"
)

#: Written for sct (the paper's box ends at the error): the form of the answer.
FEEDBACK_OUTPUT = (
    "\n\n### **Output** ###\n"
    "Return the complete corrected PDDL domain, (define (domain ...) ...), inside one ```pddl code block."
)

#: Written for sct: the initial domain-generation prompt.
GENERATION_TEMPLATE = Template(
    "### **Role** ###\n"
    "You are an expert in AI Planning (PDDL) and robotics task modeling. Your task is to write a PDDL planning "
    "domain for the task below.\n\n"
    "### **Task Description** ###\n"
    "$description\n\n"
    "$observations"
    "### **Instructions** ###\n"
    "1. Propose the predicates: object relations and intrinsic properties that describe a state.$predicate_rule\n\n"
    "2. Invent the actions: for each action give its parameters, preconditions and effects.$action_rule\n\n"
    "3. Write the PDDL domain. Prefer :strips, :typing, :negative-preconditions and :equality; where the task "
    "needs them you may also use :adl (or, imply, exists, forall, when) and :derived-predicates.\n\n"
    "### **Output** ###\n"
    "List the predicates and actions with one line of explanation each, then return the complete PDDL domain, "
    "(define (domain ...) ...), inside one ```pddl code block."
)

_PREDICATE_RULE = (
    " Use the observed predicates with their arities. You may add predicates that are not observed: they are "
    "false in every initial state and are not compared with the observations."
)
_ACTION_RULE = (
    " Name the actions and order their arguments as in the demonstrations. Each demonstrated action must be "
    "applicable in the state before it and must produce the state after it."
)


def generation_prompt(source: InductionInput) -> str:
    """The initial prompt for ``source``."""
    has_demos = bool(source.demonstrations)
    return GENERATION_TEMPLATE.substitute(
        description=source.description or "Infer the task from the demonstrations.",
        observations=_observations(source),
        predicate_rule=_PREDICATE_RULE if source.vocabulary else "",
        action_rule=_ACTION_RULE if has_demos else "",
    )


def feedback_prompt(domain: str, problem: str, error: str) -> str:
    """The paper's domain-fix prompt for one error, with the answer form appended."""
    return FEEDBACK_TEMPLATE.substitute(domain=domain, problem=problem, error=error) + FEEDBACK_OUTPUT


def _observations(source: InductionInput) -> str:
    sections = []
    if source.vocabulary:
        listed = ", ".join(f"{name}/{arity}" for name, arity in sorted(source.vocabulary.items()))
        sections.append(f"### **Observed Predicates** ###\nname/arity: {listed}")
    objects: dict[str, str | None] = {}
    for holder in (*source.demonstrations, *source.problems):
        objects.update(holder.objects)
    if objects:
        listed = ", ".join(f"{o} - {t}" if t else o for o, t in objects.items())
        typed = any(objects.values())
        note = "\nIf the domain uses :typing, use these type names." if typed else ""
        sections.append(f"### **Objects** ###\n{listed}{note}")
    for demo in source.demonstrations:
        lines = [f"### **Demonstration {demo.name}** ###"]
        for i, (state, action) in enumerate(zip(demo.states, demo.actions)):
            lines.append(f"State {i}: {format_state(state)}")
            lines.append(f"Action {i + 1}: {format_step(action)}")
        lines.append(f"State {len(demo.actions)}: {format_state(demo.states[-1])}")
        sections.append("\n".join(lines))
    for problem in source.problems:
        sections.append(f"### **Problem {problem.name}** (the domain must solve it) ###\n"
                        f"Initial State: {format_state(problem.init)}\nGoal State: {format_state(problem.goal)}")
    return "".join(s + "\n\n" for s in sections)

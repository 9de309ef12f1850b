"""The paper's prompts (App. B "Evaluation Implementation Details", App. C "Training
Implementation Details") verbatim, the functions that fill them, and its extraction rules.

The texts are the paper's boxes as they render: ``\\#\\#\\#`` is ``###``, ``\\textbf{x}`` is
``**x**``, line breaks inside a LaTeX paragraph are spaces, and ``\\par``/``\\medskip`` end a
paragraph.  Placeholders (``{Your Initial State}`` in the paper) are ``$name`` fields of a
:class:`string.Template`, so the braces the paper prints stay literal.

States, goals and plans are written in the paper's list format: an atom ``(on a b)`` is
``[on, a, b]``, a state ``[[clear, a], [on, a, b]]``, a plan ``[[unstack, c, b], [stack, c, d]]``.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from string import Template
from typing import Callable

from .errors import SctError
from .files import write_json_atomic
from .listformat import (
    FINAL_PATTERN,
    REASON_PATTERN,
    format_condition,
    format_formula,
    format_parameters,
    format_plan,
    format_state,
    paper_names,
)
from .model import Domain, Plan, Task

# --- evaluation (App. B) -----------------------------------------------------------------

#: "System Prompt for Evaluation"; the paper uses the same system prompt for training.
EVALUATION_SYSTEM_PROMPT = (
    "You are a robot assistant. Your task is to generate a plan given the initial and goal state. "
    "A plan is a sequence of actions."
)

#: The "General request" paragraph of the evaluation user prompt (rephrased during training).
GENERAL_REQUEST = (
    "Your task is to predict a set of actions that arrive at the goal state starting from the initial state. "
    "A state is defined by a set of predicates. Predicates can be static (i.e. describe invariant properties "
    "of the environment that do not change over time) or dynamic."
)

#: "User Prompt for Evaluation".
EVALUATION_USER_TEMPLATE = Template(
    "### **General request**###\n"
    "$general_request\n\n"
    "### **Possible Predicates** ### : $predicates\n\n"
    "### **Possible Actions** ###: $actions\n\n"
    "### **Problem to Solve** ###: $initial_state $goal_state\n\n"
    "### **Output** ###:Always output the final plan inside <FINAL> ... </FINAL>"
)

# --- CoT generation (App. C) -------------------------------------------------------------

#: "System Prompt for Generating Symbolic-language Alignment CoT".
COT_SYSTEM_PROMPT = (
    "### **Role** ###\n"
    "You are an expert in AI Planning (PDDL) and robotics task modeling. Your task is to generate a detailed "
    "chain-of-thought reasoning process for solving the given planning problem.\n\n"
    "### **Goal** ###\n"
    "You will be provided with:\n\n"
    "- The planning domain\n\n"
    "- The initial state\n\n"
    "- The goal state\n\n"
    "- The ground truth task plan\n\n"
    "### **Task Description** ###\n"
    "Your job is to produce a step-by-step reasoning process that explains:\n\n"
    "- Why each action was chosen\n\n"
    "- How each action changes the state\n\n"
    "- How the evolving state satisfies preconditions and leads toward the goal\n\n"
    "- The logical connections between actions, state transitions, and goal achievement\n\n"
    "- Explore a few applicable actions at each step other than the provided ground truth\n\n"
    "- **After each step, briefly reflect on why alternative actions were not chosen at that point**\n\n"
    "### **Output** ###\n"
    "You can follow the EXAMPLE reasoning provided, return the full result."
)

#: "User Prompt for Generating Symbolic-language alignment CoT" (its typos kept: "starting the").
COT_USER_TEMPLATE = Template(
    "### **Problem Setting**: ### $problem_setting\n\n"
    "### **Task Description**\n"
    "Your task is to explain how to predict a set of actions that arrive at the goal state starting the "
    "initial state.\n\n"
    "### **Task to explain**: ###\n\n"
    "Initial State: $initial_state\n\n"
    "Goal State: $goal_state\n\n"
    "Correct plan of actions: $plan\n\n"
    "### **Solution**: ### After your reasoning, put your final explanation in this format:\n\n"
    "{<REASON><ANSWER_HERE></REASON> }"
)

# --- extraction ("Code for Extracting Final Action Sequence" / "... CoT Response") ---------

#: Every bare token of a list-format text; the paper quotes each to read the list as JSON.
LIST_TOKEN_PATTERN = re.compile(r"([^,\[\]\s]+)")


def extract_final_answer(output: str) -> str | None:
    """The paper's ``extract_answer`` for ``<FINAL>``: the last match with each token quoted."""
    matches = FINAL_PATTERN.findall(output)
    if matches:
        return LIST_TOKEN_PATTERN.sub(r'"\1"', matches[-1])
    return None


def extract_reason(output: str) -> str | None:
    """The paper's ``extract_answer`` for ``<REASON>``: the last match, unchanged."""
    matches = REASON_PATTERN.findall(output)
    if matches:
        return matches[-1]
    return None


def describe_predicates(domain: Domain) -> str:
    """The domain's predicates with their parameters, e.g. ``[on, ?x, ?y], [clear, ?x]``; a
    derived predicate (ADL) is followed by its rules, ``[clear, ?x] (derived: holds when ...)``."""
    rules: dict[str, list[str]] = {}
    for axiom in domain.axioms:
        rules.setdefault(axiom.head.predicate, []).append(_rule_text(axiom))
    out = []
    for p in domain.predicates.values():
        text = "[" + ", ".join((p.name, *(q.name for q in p.parameters))) + "]"
        if p.name in rules:
            text += " (derived: " + "; or ".join(rules[p.name]) + ")"
        out.append(text)
    return ", ".join(out)


def _rule_text(axiom) -> str:
    """One derived-predicate rule: ``[clear, ?x] holds when [...]``."""
    body = axiom.body.conjuncts()
    condition = format_formula(body[0]) if len(body) == 1 else format_condition(axiom.body)
    return f"{format_formula(axiom.head)} holds when {condition}"


def describe_actions(domain: Domain) -> str:
    """Each action schema on one line: parameters, preconditions, add and delete effects; (ADL)
    then each conditional effect, ``for all [?o - obj]: when [...] adds [...]; deletes [...]``."""
    lines = []
    for schema in domain.actions.values():
        head = "[" + ", ".join((schema.name, *(p.name for p in schema.parameters))) + "]"
        line = (
            f"{head}: preconditions {format_condition(schema.precondition)}; "
            f"adds {format_state(schema.add)}; deletes {format_state(schema.delete)}"
        )
        for effect in schema.conditional:
            line += "; " + _conditional_text(effect)
        lines.append(line)
    return "\n" + "\n".join(lines)


def _conditional_text(effect) -> str:
    text = ""
    if effect.parameters:
        text = f"for all {format_parameters(effect.parameters)}: "
    if effect.condition:
        text += f"when {format_condition(effect.condition)} "
    return text + f"adds {format_state(effect.add)}; deletes {format_state(effect.delete)}"


# --- filling the templates -------------------------------------------------------------------


def evaluation_user_prompt(
    predicates: str, actions: str, initial_state: str, goal_state: str, general_request: str = GENERAL_REQUEST
) -> str:
    """The evaluation user prompt; the state fields are labelled ``Initial State:``/``Goal State:``."""
    return EVALUATION_USER_TEMPLATE.substitute(
        general_request=general_request,
        predicates=predicates,
        actions=actions,
        initial_state=f"Initial State: {initial_state}",
        goal_state=f"Goal State: {goal_state}",
    )


def cot_user_prompt(problem_setting: str, initial_state: str, goal_state: str, plan: str) -> str:
    """The CoT-generation user prompt."""
    return COT_USER_TEMPLATE.substitute(
        problem_setting=problem_setting, initial_state=initial_state, goal_state=goal_state, plan=plan
    )


def chat(system: str, user: str) -> list[dict]:
    """A two-message conversation in the OpenAI/litellm chat form."""
    return [{"role": "system", "content": system}, {"role": "user", "content": user}]


def task_names(task: Task) -> dict[str, str]:
    """How ``task``'s objects are written in its prompts and target plans: the paper's
    integers where they are unambiguous (Blocksworld: ``b3`` is ``3``), else their names."""
    return paper_names(task.objects)


def evaluation_messages(task: Task, general_request: str = GENERAL_REQUEST) -> list[dict]:
    """The evaluation conversation for ``task`` (also the training prompt, with a rephrased request)."""
    names = task_names(task)
    user = evaluation_user_prompt(
        describe_predicates(task.domain),
        describe_actions(task.domain),
        format_state(task.problem.init, names),
        format_condition(task.problem.goal, names),
        general_request,
    )
    return chat(EVALUATION_SYSTEM_PROMPT, user)


def compact_messages(task: Task, general_request: str = GENERAL_REQUEST) -> list[dict]:
    """Only the problem: one user turn with the initial state, less its type-like facts (static
    facts of one argument, such as ``(obj b2)``), and the goal; no domain text, no instructions
    (``general_request`` is not used).  For models built from scratch on one domain, which learn
    the domain from the data; static relations (``(connected a b)``) stay."""
    from .grounding.reachability import fluent_predicates

    names = task_names(task)
    fluent = fluent_predicates(task)
    init = [a for a in task.problem.init if a.predicate in fluent or len(a.args) != 1]
    user = (f"Initial State: {format_state(init, names)}\n"
            f"Goal State: {format_condition(task.problem.goal, names)}")
    return [{"role": "user", "content": user}]


def cot_messages(task: Task, plan: Plan, problem_setting: str) -> list[dict]:
    """The CoT-generation conversation: ``problem_setting`` describes the domain and task in words."""
    names = task_names(task)
    user = cot_user_prompt(
        problem_setting, format_state(task.problem.init, names), format_condition(task.problem.goal, names),
        format_plan(plan, names),
    )
    return chat(COT_SYSTEM_PROMPT, user)


# --- prompt styles: how a task is put to a model, recorded with the model ------------------------


@dataclass(frozen=True)
class PromptStyle:
    """A named way to put a planning task to a model; every style asks for ``<FINAL>`` plans."""

    name: str
    description: str
    messages: Callable[..., list[dict]]  # (task, general_request=...) -> chat messages


#: the paper's prompt is the default (pretrained models); ``compact`` suits models built from scratch
PROMPT_STYLES: dict[str, PromptStyle] = {
    style.name: style for style in (
        PromptStyle("paper", "the paper's evaluation prompt: system prompt, request, predicates, actions, "
                             "initial and goal state", evaluation_messages),
        PromptStyle("compact", "the initial and goal state only, one user turn", compact_messages),
    )
}
DEFAULT_PROMPT_STYLE = "paper"

#: the file in a model directory that records how the model was trained to be prompted
MODEL_PROMPT_FILE = "sct_prompt.json"


def prompt_style(name: str) -> PromptStyle:
    """The style called ``name``; an unknown name is an ``SctError`` listing the styles."""
    if name not in PROMPT_STYLES:
        raise SctError(f"unknown prompt style '{name}' (styles: {', '.join(PROMPT_STYLES)})")
    return PROMPT_STYLES[name]


def task_messages(task: Task, style: str = DEFAULT_PROMPT_STYLE, general_request: str = GENERAL_REQUEST) -> list[dict]:
    """The chat messages for ``task`` in the prompt style ``style``."""
    return prompt_style(style).messages(task, general_request=general_request)


def record_prompt_style(model_dir: str | Path, style: str) -> None:
    """Write into ``model_dir`` the prompt style the model is trained with."""
    prompt_style(style)
    write_json_atomic(Path(model_dir) / MODEL_PROMPT_FILE, {"prompt_style": style})


def recorded_prompt_style(model_dir: str | Path) -> str | None:
    """The prompt style recorded in ``model_dir``, or ``None`` when it records none (or is no folder)."""
    path = Path(model_dir) / MODEL_PROMPT_FILE
    if not path.is_file():
        return None
    try:
        style = json.loads(path.read_text(encoding="utf-8")).get("prompt_style")
    except (ValueError, AttributeError):
        style = None
    if not isinstance(style, str):
        raise SctError(f"{path}: not a prompt-style record (expected {{\"prompt_style\": NAME}})")
    try:
        prompt_style(style)
    except SctError as exc:
        raise SctError(f"{path}: {exc}") from None
    return style

"""Problem settings in words: built-in phrasings, optionally rephrased by a language model.

The paper rephrases the problem setting of training prompts so the model keeps its focus on
the problem rather than on one fixed wording.
"""

from __future__ import annotations

import re
from typing import Any

from sct_sdk.components import LanguageModel
from sct_sdk.model import ROOT_TYPE, Task
from sct_sdk.prompts import chat
from sct_sdk.replies import reply_texts

from .phrasing import problem_rng
from .text import join

SETTING_TEMPLATES = (
    "This is a planning problem in the '{domain}' domain. There are {n} objects: {objects}. The available "
    "actions are {actions}. Starting from the initial state, the goal is to reach a state that satisfies all "
    "{g} goal literals.",
    "A robot works in the {domain} domain with the objects {objects}. It can perform the actions {actions}. "
    "Its job is to turn the initial situation into one where the {g} goal conditions hold.",
    "Consider the {domain} world, containing {n} objects ({objects}). Actions that can be applied: {actions}. "
    "Find a sequence of these actions that transforms the initial state into a state meeting the goal "
    "({g} literals).",
    "We are given a {domain} task over the objects {objects}. Using the actions {actions}, we have to get from "
    "the initial state to a state in which every one of the {g} goal literals is true.",
)

REPHRASE_SYSTEM = "You rephrase descriptions of planning problems faithfully."
REPHRASE_USER = (
    "Rephrase the following problem setting in your own words. Keep every object name and action name exactly "
    "as written and do not add any facts.\n\n{text}\n\nAnswer with the rephrased text only."
)


def _objects(task: Task) -> str:
    by_type: dict[str, list[str]] = {}
    for name, type_name in sorted(task.objects.items()):
        by_type.setdefault(type_name, []).append(name)
    groups = [join(names) + ("" if t == ROOT_TYPE else f" ({t})") for t, names in sorted(by_type.items())]
    return "; ".join(groups) or "none"


def template_setting(task: Task, seed: int = 0) -> str:
    """One of the built-in phrasings, chosen by ``seed`` and the problem."""
    template = problem_rng(task, seed, "setting").choice(SETTING_TEMPLATES)
    goal = task.problem.goal
    goal_size = len(goal.positive) + len(goal.negative) + len(goal.equal) + len(goal.not_equal) + len(goal.formulas)
    return template.format(domain=task.domain.name, n=len(task.objects), objects=_objects(task),
                           actions=join(task.domain.actions), g=goal_size)


def _keeps_names(text: str, task: Task) -> bool:
    lowered = text.lower()
    names = [*task.objects, *task.domain.actions]
    return all(re.search(rf"(?<![\w-]){re.escape(n.lower())}(?![\w-])", lowered) for n in names)


def paraphrase_problem(task: Task, seed: int = 0, model: LanguageModel | None = None, **options: Any) -> str:
    """The problem setting in words.  With ``model``, the built-in phrasing is rephrased by it;
    a reply that drops an object or action name is not used (the built-in phrasing is returned)."""
    text = template_setting(task, seed)
    if model is None:
        return text
    reply = reply_texts(model.chat(chat(REPHRASE_SYSTEM, REPHRASE_USER.format(text=text)), **options))[0].strip()
    return reply if reply and _keeps_names(reply, task) else text

"""The paper's prompts, verbatim, and its <FINAL>/<REASON> extraction rules (sct_sdk.prompts)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from .conftest import IPC_CORPUS, REPO
from sct_sdk import Atom, Condition, Plan, Sct
from sct_sdk import prompts as P

PAPER_CANDIDATES = [REPO.parent / "shared/paper/self-criteach.tex", Path("/work/shared/paper/self-criteach.tex")]
PAPER = next((p for p in PAPER_CANDIDATES if p.exists()), None)
needs_paper = pytest.mark.skipif(PAPER is None, reason="paper source not found")


def paper_box(title: str) -> str:
    """The text of the paper's tcolorbox called ``title``, LaTeX markup rendered, spaces collapsed."""
    source = PAPER.read_text(encoding="utf-8")
    start = source.index(f"title={title}")
    body = source[source.index("]", start) + 1: source.index(r"\end{tcolorbox}", start)]
    body = re.sub(r"\\textbf\{([^}]*)\}", r"**\1**", body)
    body = re.sub(r"\\texttt\{([^}]*)\}", r"\1", body)
    for latex, text in ((r"\par", " "), (r"\medskip", " "), (r"\#", "#"), (r"\_", "_"), (r"\{", "{"), (r"\}", "}")):
        body = body.replace(latex, text)
    return collapse(body)


def collapse(text: str) -> str:
    return " ".join(text.split())


@needs_paper
def test_evaluation_system_prompt_is_the_papers():
    assert collapse(P.EVALUATION_SYSTEM_PROMPT) == paper_box("System Prompt for Evaluation")


@needs_paper
def test_evaluation_user_prompt_is_the_papers():
    filled = P.EVALUATION_USER_TEMPLATE.substitute(
        general_request=P.GENERAL_REQUEST, predicates="{Your Predicates}", actions="{Your Actions}",
        initial_state="{Initial State}", goal_state="{Goal State}",
    )
    assert collapse(filled) == paper_box("User Prompt for Evaluation")


@needs_paper
def test_cot_prompts_are_the_papers():
    assert collapse(P.COT_SYSTEM_PROMPT) == paper_box("System Prompt for Generating Symbolic-language Alignment CoT")
    filled = P.cot_user_prompt("{Your Problem Setting}", "{Your Initial State}", "{Your Goal State}",
                               "{Your Symbolic Plan}")
    assert collapse(filled) == paper_box("User Prompt for Generating Symbolic-language alignment CoT")


@needs_paper
def test_extraction_patterns_are_the_papers():
    source = PAPER.read_text(encoding="utf-8")
    for pattern in (P.FINAL_PATTERN.pattern, P.REASON_PATTERN.pattern, P.LIST_TOKEN_PATTERN.pattern):
        assert f"r'{pattern}'" in source


def test_key_sentences_verbatim():
    # spot checks that hold even without the paper source at hand
    assert "Explore a few applicable actions at each step other than the provided ground truth" in P.COT_SYSTEM_PROMPT
    assert ("- **After each step, briefly reflect on why alternative actions were not chosen at that point**"
            in P.COT_SYSTEM_PROMPT)
    assert P.COT_SYSTEM_PROMPT.endswith("You can follow the EXAMPLE reasoning provided, return the full result.")
    assert P.EVALUATION_SYSTEM_PROMPT == (
        "You are a robot assistant. Your task is to generate a plan given the initial and goal state. "
        "A plan is a sequence of actions.")
    user = P.cot_user_prompt("S", "I", "G", "PLAN")
    assert "arrive at the goal state starting the initial state." in user  # the paper's wording, kept
    assert user.endswith("put your final explanation in this format:\n\n{<REASON><ANSWER_HERE></REASON> }")
    assert "Initial State: I\n\nGoal State: G\n\nCorrect plan of actions: PLAN" in user


def test_extract_final_answer_takes_the_last_match_and_quotes_tokens():
    text = "draft <FINAL>[[pick-up, a]]</FINAL> then <FINAL>[[unstack, c, b], [stack, c, d]]</FINAL> done"
    assert P.extract_final_answer(text) == '[["unstack", "c", "b"], ["stack", "c", "d"]]'
    assert P.extract_final_answer("no tags here") is None


def test_extract_final_answer_ignores_an_unclosed_opening_tag():
    # the capture may not contain another <FINAL>: the inner, closed one is taken
    assert P.extract_final_answer("<FINAL> oops <FINAL>[[a, 1]]</FINAL>") == '[["a", "1"]]'


def test_extract_reason_last_match_unchanged():
    text = "<REASON>first</REASON> noise <REASON>\n second, with [x, y]\n</REASON>"
    assert P.extract_reason(text) == "\n second, with [x, y]\n"
    assert P.extract_reason("<REASON>never closed") is None


def test_list_format_of_atoms_states_goals_and_plans():
    state = frozenset({Atom("on", ("c", "b")), Atom("clear", ("a",)), Atom("handempty")})
    assert P.format_state(state) == "[[clear, a], [handempty], [on, c, b]]"
    assert P.format_plan(Plan.of([("unstack", "c", "b"), ("stack", "c", "d")])) == "[[unstack, c, b], [stack, c, d]]"
    goal = Condition(positive=(Atom("on", ("a", "b")),), negative=(Atom("clear", ("b",)),), not_equal=(("a", "b"),))
    assert P.format_condition(goal) == "[[on, a, b], [not, [clear, b]], [not, [=, a, b]]]"


@pytest.fixture(scope="module")
def blocks_task():
    return Sct().load_task(IPC_CORPUS / "blocks/domain.pddl", IPC_CORPUS / "blocks/probBLOCKS-4-2.pddl")


def test_evaluation_messages_for_a_task(blocks_task):
    system, user = P.evaluation_messages(blocks_task)
    assert system == {"role": "system", "content": P.EVALUATION_SYSTEM_PROMPT}
    text = user["content"]
    assert user["role"] == "user"
    assert ("### **Possible Predicates** ### : [on, ?x, ?y], [ontable, ?x], [clear, ?x], [handempty], "
            "[holding, ?x]") in text
    assert ("[unstack, ?x, ?y]: preconditions [[on, ?x, ?y], [clear, ?x], [handempty]]; adds [[clear, ?y], "
            "[holding, ?x]]; deletes [[clear, ?x], [handempty], [on, ?x, ?y]]") in text
    assert ("### **Problem to Solve** ###: Initial State: [[clear, a], [clear, c], [clear, d], [handempty], "
            "[on, c, b], [ontable, a], [ontable, b], [ontable, d]] Goal State: [[on, a, b], [on, b, c], [on, c, d]]"
            ) in text
    assert text.endswith("Always output the final plan inside <FINAL> ... </FINAL>")


def test_cot_messages_for_a_task(blocks_task):
    plan = Plan.of([("unstack", "c", "b"), ("stack", "c", "d")])
    system, user = P.cot_messages(blocks_task, plan, "A blocks world.")
    assert system["content"] == P.COT_SYSTEM_PROMPT
    assert user["content"].startswith("### **Problem Setting**: ### A blocks world.\n")
    assert "Correct plan of actions: [[unstack, c, b], [stack, c, d]]" in user["content"]
    assert "Goal State: [[on, a, b], [on, b, c], [on, c, d]]" in user["content"]

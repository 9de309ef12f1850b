"""The ``symbolic`` and ``symbol-only`` CoT writers (plugins/sct_cot) on real problems and traces."""

from __future__ import annotations

import hashlib
import itertools
import os
import re
import subprocess
import sys

import pytest

from .conftest import IPC_CORPUS, REPO
from sct_sdk import Atom, Plan, Sct, SctError, SearchTrace, Step, Task, TraceStep
from sct_sdk.components import CotWriter
from sct_sdk.planners import DeadEnd
from sct_cot import SymbolicCotWriter, SymbolOnlyCotWriter
from sct_cot.actions import ground
from sct_cot.alternatives import VerdictKind, judge
from sct_cot.causal import Link
from sct_cot.story import PlanStory

BLOCKS = IPC_CORPUS / "blocks"
#: Fast Downward's plan for probBLOCKS-4-2 (reference.json), also what gbfs finds.
PLAN_4_2 = Plan.of([s.split() for s in (
    "unstack c b", "stack c d", "pick-up b", "stack b c", "pick-up a", "stack a b")])
#: a valid plan with a detour (pick-up a, put-down a at steps 3-4).
DETOUR_PLAN = Plan.of([s.split() for s in (
    "unstack c b", "stack c d", "pick-up a", "put-down a", "pick-up b", "stack b c", "pick-up a", "stack a b")])
ACTION_MENTION = re.compile(r"\[(?:pick-up|put-down|stack|unstack)(?:, [a-z]+)+\]")


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


@pytest.fixture(scope="module")
def task(sct) -> Task:
    return sct.load_task(BLOCKS / "domain.pddl", BLOCKS / "probBLOCKS-4-2.pddl")


def applicable_actions(task: Task, state) -> set[str]:
    """Every ground action applicable in ``state``, by brute force over the objects (test oracle)."""
    out = set()
    for schema in task.domain.actions.values():
        for args in itertools.product(sorted(task.objects), repeat=schema.arity):
            binding = {p.name: a for p, a in zip(schema.parameters, args)}
            if all(a.substitute(binding) in state for a in schema.precondition.positive) and not any(
                    a.substitute(binding) in state for a in schema.precondition.negative):
                out.add("[" + ", ".join((schema.name, *args)) + "]")
    return out


def sections(text: str) -> list[str]:
    """The per-step paragraphs of a symbolic CoT (between the overview and the conclusion)."""
    return text.split("\n\n")[1:-2]


def final_plan(sct: Sct, task: Task, text: str) -> Plan:
    assert text.rstrip().endswith("</FINAL>")
    return sct.parse_plan(text, task)


# --- registration ---------------------------------------------------------------------------


def test_writers_are_registered_as_cot_writers(sct):
    assert {"symbolic", "symbol-only", "llm"} <= set(sct.cot_writers.names())
    for name in ("symbolic", "symbol-only", "llm"):
        assert isinstance(sct.cot_writers.get(name), CotWriter)


# --- the four aspects -------------------------------------------------------------------------


def test_four_aspects_with_concrete_atoms(sct, task):
    text = SymbolicCotWriter().write(task, PLAN_4_2)
    steps = sections(text)
    assert len(steps) == 6
    first = steps[0]
    # plan explanation: the causal links of step 1 name the atoms and the steps they serve
    assert "[holding, c]" in first and "step 2 [stack, c, d]" in first
    assert "[clear, b]" in first and "step 3 [pick-up, b]" in first
    # state-transition check: preconditions, effects, new state
    assert "[on, c, b], [clear, c] and [handempty]" in first
    assert "[holding, c] and [clear, b]" in first and "[clear, c], [handempty] and [on, c, b]" in first
    assert "[[clear, a], [clear, b], [clear, d], [holding, c], [ontable, a], [ontable, b], [ontable, d]]" in first
    # alternative exploration: the other applicable actions with a reason naming an atom
    assert "[pick-up, a]" in first and "[pick-up, d]" in first
    assert re.search(r"- .*\[pick-up, d\].*\[handempty\]", first)
    # failure backtracking: a violation traced back to the decision at this step
    assert first.count("Backtracking:") == 1 and "[handempty]" in first.split("Backtracking:")[1]
    # goal progress is explained at the steps that achieve the goal literals
    assert "[on, c, d]" in steps[1] and "goal" in steps[1].split("\n")[1]
    assert "[on, a, b]" in steps[5].split("\n")[1]
    assert "[on, c, d] " in text.split("\n\n")[0] and "step 2" in text.split("\n\n")[0]


def test_final_plan_parses_back_and_validates(sct, task):
    text = SymbolicCotWriter().write(task, PLAN_4_2)
    plan = final_plan(sct, task, text)
    assert plan == PLAN_4_2
    assert sct.validate(task, plan).success
    assert text.endswith(
        "<FINAL>[[unstack, c, b], [stack, c, d], [pick-up, b], [stack, b, c], [pick-up, a], [stack, a, b]]</FINAL>")


def test_alternatives_are_exactly_the_other_applicable_actions(sct, task):
    story = PlanStory.of(task, DETOUR_PLAN)
    text = SymbolicCotWriter(max_alternatives=5).write(task, DETOUR_PLAN)
    for t, section in enumerate(sections(text)):
        chosen = "[" + ", ".join(DETOUR_PLAN[t].as_list()) + "]"
        expected = applicable_actions(task, story.states[t]) - {chosen}
        listings = [set(ACTION_MENTION.findall(line)) for line in section.split("\n")]
        assert expected in listings, (t, expected)
        considered = [ACTION_MENTION.findall(line)[0] for line in section.split("\n") if line.startswith("- ")]
        assert set(considered) == expected  # max_alternatives=5 exceeds every step's count


def test_max_alternatives_limits_the_reasoned_ones(task):
    text = SymbolicCotWriter(max_alternatives=1).write(task, PLAN_4_2)
    for section in sections(text):
        assert sum(line.startswith("- ") for line in section.split("\n")) == 1


def test_a_loop_in_the_plan_is_called_a_detour(task):
    assert PlanStory.of(task, DETOUR_PLAN).loops == [(2, 3)]  # pick-up a, put-down a
    steps = sections(SymbolicCotWriter().write(task, DETOUR_PLAN))
    for t in (2, 3):
        explanation = steps[t].split("\n")[1]
        assert "steps 3" in explanation.lower() and "4" in explanation
        assert any(word in explanation for word in ("detour", "loop", "left out"))
    assert not any(word in steps[4].split("\n")[1] for word in ("detour", "loop"))


# --- determinism -------------------------------------------------------------------------------


def test_same_seed_same_text_other_seeds_vary(task):
    texts = {seed: SymbolicCotWriter(seed=seed).write(task, PLAN_4_2) for seed in range(4)}
    assert SymbolicCotWriter(seed=0).write(task, PLAN_4_2) == texts[0]
    assert len(set(texts.values())) > 1
    # only the wording varies: the facts and the plan are the same
    assert {t.rsplit("<FINAL>", 1)[1] for t in texts.values()} == {texts[0].rsplit("<FINAL>", 1)[1]}


def test_text_does_not_depend_on_the_hash_seed(task):
    script = (
        "import hashlib; from sct_sdk import Sct, Plan; from sct_cot import SymbolicCotWriter;"
        f"s = Sct(); t = s.load_task({str(BLOCKS / 'domain.pddl')!r}, {str(BLOCKS / 'probBLOCKS-4-2.pddl')!r});"
        f"p = Plan.of([x.split() for x in {[' '.join(s.as_list()) for s in PLAN_4_2]!r}]);"
        "print(hashlib.sha256(SymbolicCotWriter().write(t, p).encode()).hexdigest())"
    )
    digests = set()
    for hash_seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        out = subprocess.run([sys.executable, "-c", script], env=env, cwd=REPO, capture_output=True, text=True,
                             check=True)
        digests.add(out.stdout.strip())
    assert digests == {hashlib.sha256(SymbolicCotWriter().write(task, PLAN_4_2).encode()).hexdigest()}


# --- traces: heuristics and dead ends -------------------------------------------------------------


def test_hand_made_trace_with_a_dead_end_and_heuristics(sct, task):
    story = PlanStory.of(task, PLAN_4_2)
    heuristics = [6, 6, 4, 4, 2, 1]
    steps = tuple(TraceStep(s.state, s.action, s.alternatives, h) for s, h in zip(story.trace.steps, heuristics))
    dead_state = ground(task, Step("pick-up", ("d",))).apply(story.states[0])
    trace = SearchTrace(steps, story.states[-1], (DeadEnd(0, Step("pick-up", ("d",)), dead_state, "no way on"),))
    text = SymbolicCotWriter().write(task, PLAN_4_2, trace)
    first = sections(text)[0]
    backtracking = first.split("Backtracking:")[1]
    assert "[pick-up, d]" in backtracking and "(no way on)" in backtracking
    assert "[holding, d]" in backtracking  # what the dead-end state gained
    assert "[handempty]" in backtracking  # ... and lost
    assert "step 1" in backtracking and "[unstack, c, b]" in backtracking
    for t, values in ((0, ("6",)), (1, ("6", "4")), (5, ("1", "0"))):  # heuristic values from the trace
        line, = [x for x in sections(text)[t].split("\n") if "heuristic" in x or "estimated distance" in x]
        assert all(v in line for v in values)
    assert re.search(r"1 branch ended|1 dead-end branch|during the search: 1\.", text.split("\n\n")[-2])


def test_real_gbfs_trace_with_dead_ends(sct):
    # dead ends met at most twice per step, so the text names each (max_dead_ends)
    task = sct.load_task(IPC_CORPUS / "barman-sat11-strips/domain.pddl",
                         IPC_CORPUS / "barman-sat11-strips/pfile06-022.pddl")
    result = sct.solve(task, planner="gbfs", trace=True, timeout_s=30)
    assert result.solved and result.trace.dead_ends
    text = SymbolicCotWriter().write(task, result.plan, result.trace)
    assert final_plan(sct, task, text) == result.plan and sct.validate(task, result.plan).success
    paragraphs = sections(text)
    for dead_end in result.trace.dead_ends:
        section = paragraphs[dead_end.at_step]
        assert "Backtracking:" in section and dead_end.reason in section
        assert "[" + ", ".join(dead_end.action.as_list()) + "]" in section.split("Backtracking:")[1]


def test_real_gbfs_trace_on_blocks(sct, task):
    result = sct.solve(task, planner="gbfs", trace=True)
    text = SymbolicCotWriter().write(task, result.plan, result.trace)
    assert final_plan(sct, task, text) == result.plan
    for t, section in enumerate(sections(text)):
        alternatives = {"[" + ", ".join(a.as_list()) + "]" for a in result.trace.steps[t].alternatives}
        assert alternatives == applicable_actions(task, result.trace.steps[t].state) - {
            "[" + ", ".join(result.plan[t].as_list()) + "]"}
        assert any(set(ACTION_MENTION.findall(line)) == alternatives for line in section.split("\n"))


def test_trace_of_another_plan_is_refused(task):
    story = PlanStory.of(task, PLAN_4_2)
    with pytest.raises(SctError, match="does not follow the plan"):
        SymbolicCotWriter().write(task, DETOUR_PLAN, story.trace)


def test_inexecutable_plan_is_refused(task):
    with pytest.raises(SctError, match=r"step 2 \(stack b c\) is not applicable: \(holding b\)"):
        SymbolicCotWriter().write(task, Plan.of([("unstack", "c", "b"), ("stack", "b", "c")]))


# --- causal links and verdicts -------------------------------------------------------------------------


def test_causal_links_of_the_blocks_plan(task):
    links = {(k.producer, k.consumer, str(k.atom)) for k in PlanStory.of(task, PLAN_4_2).links}
    assert links == {
        (0, 1, "(holding c)"), (0, 2, "(clear b)"),
        (1, 2, "(handempty)"), (1, 3, "(clear c)"), (1, None, "(on c d)"),
        (2, 3, "(holding b)"),
        (3, 4, "(handempty)"), (3, 5, "(clear b)"), (3, None, "(on b c)"),
        (4, 5, "(holding a)"),
        (5, None, "(on a b)"),
    }


def test_verdicts_name_the_atom_and_the_step(task):
    story = PlanStory.of(task, DETOUR_PLAN)

    def verdict(t: int, step: str):
        return judge(ground(task, Step(*step.split()[:1], tuple(step.split()[1:]))), t, story.steps, story.states,
                     story.goal)

    reverses = verdict(1, "stack c b")
    assert reverses.kind is VerdictKind.REVERSES and reverses.step == 0
    breaks = verdict(1, "put-down c")
    assert breaks.kind is VerdictKind.BREAKS and breaks.step == 1 and breaks.atoms == (Atom("holding", ("c",)),)
    undoes = verdict(4, "unstack c d")
    assert undoes.kind is VerdictKind.UNDOES_GOAL and undoes.atoms == (Atom("on", ("c", "d")),)
    premature = verdict(0, "pick-up a")
    assert premature.kind is VerdictKind.BREAKS and premature.later_in_plan == 2


SWITCHES_DOMAIN = """(define (domain switches) (:requirements :strips :negative-preconditions)
  (:predicates (on ?s) (locked))
  (:action unlock :parameters () :precondition (locked) :effect (not (locked)))
  (:action turn-on :parameters (?s) :precondition (and (not (on ?s)) (not (locked))) :effect (on ?s))
  (:action turn-off :parameters (?s) :precondition (on ?s) :effect (not (on ?s))))"""
SWITCHES_PROBLEM = """(define (problem two) (:domain switches) (:objects s1 s2)
  (:init (locked)) (:goal (on s1)))"""


@pytest.fixture(scope="module")
def switches(sct) -> Task:
    domain = sct.parse_domain(SWITCHES_DOMAIN)
    return Task(domain, sct.parse_problem(SWITCHES_PROBLEM, domain))


def test_negative_preconditions_and_redundant_alternatives(sct, switches):
    plan = Plan.of([("unlock",), ("turn-on", "s1")])
    story = PlanStory.of(switches, plan)
    assert story.links == [Link(0, 1, Atom("locked"), negated=True), Link(1, None, Atom("on", ("s1",)))]
    text = SymbolicCotWriter().write(switches, plan)
    unlock, turn_on = sections(text)
    assert "[locked]" in unlock.split("\n")[1] and "step 2 [turn-on, s1]" in unlock.split("\n")[1]
    assert "[unlock]" in unlock and ("only applicable action" in unlock or "no alternative" in unlock.lower()
                                     or "forced" in unlock)
    assert "[on, s1] and [locked]" in turn_on  # the negative preconditions, checked
    redundant = judge(ground(switches, Step("turn-on", ("s2",))), 1, story.steps, story.states, story.goal)
    assert redundant.kind is VerdictKind.REDUNDANT and redundant.atoms == (Atom("on", ("s2",)),)
    assert re.search(r"- \[turn-on, s2\].*\[on, s2\]", turn_on)
    assert final_plan(sct, switches, text) == plan


def test_empty_plan_when_the_goal_already_holds(sct, switches):
    task = Task(switches.domain, sct.parse_problem(
        "(define (problem done) (:domain switches) (:objects s1) (:init (on s1)) (:goal (on s1)))", switches.domain))
    text = SymbolicCotWriter().write(task, Plan())
    overview, conclusion, final = text.split("\n\n")
    assert "Initial state: [[on, s1]]." in overview
    assert any(p in overview for p in ("already hold", "satisfies every goal literal", "true from the start"))
    assert "step 0" not in conclusion and "goal" in conclusion
    assert final == "<FINAL>[]</FINAL>"
    # symbol-only writes objects as the prompt does: the one object s1 is the paper's integer 1
    assert SymbolOnlyCotWriter().write(task, Plan()) == "Final state: [[on, 1]]\n\n<FINAL>[]</FINAL>"


# --- symbol-only --------------------------------------------------------------------------------------


def test_symbol_only_writes_the_raw_trace(sct, task):
    text = SymbolOnlyCotWriter().write(task, PLAN_4_2)
    lines = text.split("\n")
    assert lines[:3] == [
        "State 0: [[clear, a], [clear, c], [clear, d], [handempty], [on, c, b], [ontable, a], [ontable, b], "
        "[ontable, d]]",
        "Action 1: [unstack, c, b]",
        "State 1: [[clear, a], [clear, b], [clear, d], [holding, c], [ontable, a], [ontable, b], [ontable, d]]",
    ]
    assert lines[11] == "Action 6: [stack, a, b]"
    assert lines[12] == "Final state: [[clear, a], [handempty], [on, a, b], [on, b, c], [on, c, d], [ontable, d]]"
    assert final_plan(sct, task, text) == PLAN_4_2
    words = set(re.findall(r"[a-z]{4,}", text.split("<FINAL>")[0].lower()))
    assert words <= {"state", "action", "final", "clear", "handempty", "ontable", "holding", "pick", "unstack", "stack"}


def test_symbol_only_lists_static_facts_once(sct):
    task = sct.load_task(IPC_CORPUS / "pegsol-08-strips/domain.pddl", IPC_CORPUS / "pegsol-08-strips/p01.pddl")
    plan = sct.solve(task, planner="gbfs").plan
    lines = SymbolOnlyCotWriter().write(task, plan).split("\n")
    assert lines[0].startswith("Static: [[in-line, ")
    assert all("in-line" not in line for line in lines[1:])

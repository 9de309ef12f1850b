"""Consumers of ADL tasks (issue 15): the CoT writers, the prompts, the rewards and the data
stage on tasks with conditional effects, formula preconditions and goals, and derived predicates.

Tasks are built from the model classes: a briefcase that carries what is in it
(``(forall (?o - obj) (when (in ?o) ...))``) with the goal "every object at home, out of the
briefcase", and a block world whose ``clear`` is derived (``(not (exists (?y) (on ?y ?x)))``)
and whose ``to-table`` asks for a formula instead.
"""

from __future__ import annotations

import random
import re

import pytest
from sct_cot import SymbolicCotWriter, SymbolOnlyCotWriter
from sct_cot.actions import ground
from sct_cot.alternatives import VerdictKind, judge

from sct_sdk import Sct
from sct_sdk.errors import SctError
from sct_sdk.grounding import compile_task
from sct_sdk.model import (
    ActionSchema,
    Axiom,
    Condition,
    Domain,
    Exists,
    Forall,
    Not,
    Plan,
    PredicateDef,
    Problem,
    Step,
    Task,
)

from .adl_tasks import HOME_GOAL, A, P, bfs, briefcase_task

#: fetch a from l1 and b from l2; a rides along to l2 and home.
BRIEFCASE_PLAN = Plan.of([s.split() for s in (
    "move home l1", "put-in a l1", "move l1 l2", "put-in b l2", "move l2 home", "take-out a", "take-out b")])


def derived_blocks_task() -> Task:
    """Blocks without a hand; ``clear`` is derived, ``to-table`` states it as a formula."""
    b = lambda name: P(name, "block")  # noqa: E731
    on, clear, table = (lambda x, y: A("on", x, y)), (lambda x: A("clear", x)), (lambda x: A("ontable", x))
    nothing_on = Forall((b("?z"),), Not(on("?z", "?x")))
    domain = Domain(
        "dblocks", (":adl", ":derived-predicates"), {"object": None, "block": "object"}, {},
        {"on": PredicateDef("on", (b("?x"), b("?y"))), "ontable": PredicateDef("ontable", (b("?x"),)),
         "clear": PredicateDef("clear", (b("?x"),))},
        {},
        {"move": ActionSchema("move", (b("?x"), b("?y"), b("?z")),
                              Condition((on("?x", "?y"), clear("?x"), clear("?z")), not_equal=(("?x", "?z"),)),
                              (on("?x", "?z"),), (on("?x", "?y"),)),
         "to-table": ActionSchema("to-table", (b("?x"), b("?y")), Condition((on("?x", "?y"),), formulas=(nothing_on,)),
                                  (table("?x"),), (on("?x", "?y"),)),
         "from-table": ActionSchema("from-table", (b("?x"), b("?z")),
                                    Condition((table("?x"), clear("?x"), clear("?z")), not_equal=(("?x", "?z"),)),
                                    (on("?x", "?z"),), (table("?x"),))},
        axioms=(Axiom(clear("?x"), (b("?x"),), Condition(formulas=(Not(Exists((b("?y"),), on("?y", "?x"))),))),))
    problem = Problem("tower", "dblocks", {"a": "block", "b": "block", "c": "block"},
                      frozenset({on("c", "a"), table("a"), table("b")}), Condition((on("a", "b"), on("b", "c"))))
    return Task(domain, problem)


BLOCKS_PLAN = Plan.of([s.split() for s in ("to-table c a", "from-table b c", "from-table a b")])


def bfs_plan(task: Task) -> Plan:
    """A shortest plan by breadth-first search over the grounded task (its ``apply``)."""
    steps = bfs(compile_task(task))
    assert steps is not None, "no plan"
    return Plan(tuple(steps))


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


def sections(text: str) -> list[str]:
    """The per-step paragraphs of a symbolic CoT."""
    return text.split("\n\n")[1:-2]


def effects_line(section: str) -> str:
    return next(line for line in section.split("\n") if " adds " in line or "it adds" in line or "Effects" in line)


# --- the symbolic CoT -----------------------------------------------------------------------------


def test_the_plans_are_valid_and_shortest(sct):
    for task, plan in ((briefcase_task(), BRIEFCASE_PLAN), (derived_blocks_task(), BLOCKS_PLAN)):
        result = sct.validate(task, plan)
        assert result.valid and result.goal_reached, result
        assert len(bfs_plan(task)) == len(plan)


def test_effects_are_reported_as_they_fired():
    text = SymbolicCotWriter().write(briefcase_task(), BRIEFCASE_PLAN)
    steps = sections(text)
    assert len(steps) == 7
    # step 1 moves the empty briefcase: nothing is carried, no 'at' atom changes
    assert "[at," not in effects_line(steps[0])
    # step 3 carries a (in the briefcase) from l1 to l2, and not b (which waits at l2)
    line = effects_line(steps[2])
    assert "[at, a, l2]" in line and "[at, a, l1]" in line and "[at, b" not in line
    assert line.index("[at, a, l2]") < line.index("[at, a, l1]")  # added, then deleted
    # step 5 carries both home
    line = effects_line(steps[4])
    assert all(a in line for a in ("[at, a, home]", "[at, b, home]", "[at, a, l2]", "[at, b, l2]"))
    # the states written after each step are the validator's
    states = [re.search(r"^(?:New state: |The state is now |Resulting state: )(\[.*\])\.$", step, re.M).group(1)
              for step in steps]
    assert states[2] == "[[at, a, l2], [at, b, l2], [bat, l2], [in, a]]"
    assert states[4] == "[[at, a, home], [at, b, home], [bat, home], [in, a], [in, b]]"


def test_the_formula_goal_is_written_and_explained_by_the_atoms_it_relies_on():
    text = SymbolicCotWriter().write(briefcase_task(), BRIEFCASE_PLAN)
    overview, steps = text.split("\n\n")[0], sections(text)
    assert "[forall, [?o - obj], [and, [at, ?o, home], [not, [in, ?o]]]]" in overview
    # the goal's instances have producers: step 5 brings both home, steps 6 and 7 empty the case
    assert "[at, a, home]" in overview and "step 5" in overview
    assert "goal" in steps[4].split("\n")[1] and "[at, b, home]" in steps[4].split("\n")[1]
    assert "[in, b]" in steps[6].split("\n")[1] and "goal" in steps[6].split("\n")[1]


def test_an_alternative_that_makes_the_rest_of_the_plan_miss_the_goal():
    task = briefcase_task()
    from sct_cot.story import PlanStory

    story = PlanStory.of(task, BRIEFCASE_PLAN)
    # before step 7, b is still in the briefcase: moving it away makes take-out b drop it at l1
    verdict = judge(ground(task, Step("move", ("home", "l1"))), 6, story.steps, story.states, story.goal,
                    story.dynamics)
    assert verdict.kind is VerdictKind.MISSES_GOAL and verdict.atoms == HOME_GOAL.formulas
    # the STRIPS reading of the same step (no dynamics) would call it redundant
    assert judge(ground(task, Step("move", ("home", "l1"))), 6, story.steps, story.states,
                 story.goal).kind is not VerdictKind.MISSES_GOAL


def test_derived_atoms_are_part_of_the_states_and_formula_preconditions_are_checked():
    task = derived_blocks_task()
    text = SymbolicCotWriter().write(task, BLOCKS_PLAN)
    steps = sections(text)
    assert text.startswith("Initial state: [[clear, b], [clear, c], [on, c, a], [ontable, a], [ontable, b]].")
    # to-table's formula, bound to the step's arguments, is checked in list notation
    assert "[forall, [?z - block], [not, [on, ?z, c]]]" in steps[0]
    # moving c off a makes the derived (clear a) true; stacking b on c makes (clear c) false
    assert re.search(r"\[clear, a\] now holds", steps[0])
    assert re.search(r"\[clear, c\] no longer holds", steps[1])
    # the derived atom links step 1 to step 3, which needs (clear a)
    assert "[clear, a]" in steps[0].split("\n")[1] and "step 3" in steps[0].split("\n")[1]


def test_no_generated_atom_is_ever_written(sct):
    for task, plan in ((briefcase_task(), BRIEFCASE_PLAN), (derived_blocks_task(), BLOCKS_PLAN)):
        assert any(a.predicate.startswith("@") for a in compile_task(task).atoms)  # the grounder made some
        result = sct.solve(task, "gbfs", trace=True, timeout_s=30)
        assert result.solved
        for writer in ("symbolic", "symbol-only", "compact"):
            for p, trace in ((plan, None), (result.plan, result.trace)):
                text = sct.cot_writers.get(writer).write(task, p, trace)
                assert "@" not in text, (writer, text)
                assert text.endswith("</FINAL>")


def test_the_symbol_only_states_are_the_validators_with_the_derived_atoms(sct):
    task = derived_blocks_task()
    text = SymbolOnlyCotWriter().write(task, BLOCKS_PLAN)
    assert "Final state: [[clear, a], [on, a, b], [on, b, c], [ontable, c]]" in text
    briefcase = SymbolOnlyCotWriter().write(briefcase_task(), BRIEFCASE_PLAN)
    assert "State 3: [[at, a, l2], [at, b, l2], [bat, l2], [in, a]]" in briefcase


def test_the_compact_cot_counts_the_formula_goal_and_its_fired_effects(sct):
    text = sct.cot_writers.get("compact").write(briefcase_task(), BRIEFCASE_PLAN)
    lines = text.split("\n")
    assert lines[2] == ("1 goals left; [move, l1, l2] needs [[bat, l1]] adds [[at, a, l2], [bat, l2]] "
                        "deletes [[at, a, l1], [bat, l1]]")
    assert lines[7] == "0 goals left"
    blocks = sct.cot_writers.get("compact").write(derived_blocks_task(), BLOCKS_PLAN).split("\n")
    assert blocks[0].startswith("2 goals left; [to-table, c, a] needs [[on, c, a], [forall, [?z - block], [not, [on, ?z, c]]]]")


def test_an_inapplicable_step_names_the_failing_condition():
    from sct_cot.story import PlanStory

    with pytest.raises(SctError, match=r"step 1 \(from-table a b\) is not applicable: \(clear a\) does not hold"):
        PlanStory.of(derived_blocks_task(), Plan.of([("from-table", "a", "b")]))
    with pytest.raises(SctError, match=r"step 1 \(to-table a c\) is not applicable: \(on a c\) does not hold"):
        PlanStory.of(derived_blocks_task(), Plan.of([("to-table", "a", "c")]))


def test_strips_phrasings_do_not_depend_on_the_new_goal_field():
    """Conditions gained ``formulas``: a STRIPS problem keeps the phrasings it had before."""
    from sct_cot.phrasing import _goal_key

    goal = Condition((A("on", "a", "b"),), (A("clear", "b"),))
    assert _goal_key(goal) == ("Condition(positive=(Atom(predicate='on', args=('a', 'b')),), negative=(Atom("
                               "predicate='clear', args=('b',)),), equal=(), not_equal=())")


# --- prompts, rewards and data ------------------------------------------------------------------


def test_prompts_show_formulas_conditional_effects_and_derived_rules():
    from sct_sdk.prompts import (
        describe_actions,
        describe_predicates,
        evaluation_messages,
    )

    user = evaluation_messages(briefcase_task())[1]["content"]
    assert "Goal State: [[forall, [?o - obj], [and, [at, ?o, home], [not, [in, ?o]]]]]" in user
    assert "for all [?o - obj]: when [[in, ?o]] adds [[at, ?o, ?t]]; deletes [[at, ?o, ?f]]" in user
    blocks = derived_blocks_task().domain
    assert "[clear, ?x] (derived: [clear, ?x] holds when [not, [exists, [?y - block], [on, ?y, ?x]]])" in \
        describe_predicates(blocks)
    assert "[to-table, ?x, ?y]: preconditions [[on, ?x, ?y], [forall, [?z - block], [not, [on, ?z, ?x]]]]" in \
        describe_actions(blocks)


def test_rewards_on_adl_tasks(sct):
    from sct_rewards import DomainRewards

    for task, plan, bad in ((briefcase_task(), BRIEFCASE_PLAN, BRIEFCASE_PLAN.steps[:5]),
                            (derived_blocks_task(), BLOCKS_PLAN, BLOCKS_PLAN.steps[1:])):
        rewards = DomainRewards(sct, domains={task.domain.name: task.domain})
        columns = {"domain": [task.domain.name] * 2, "problem_pddl": [sct.write_problem(task.problem, task.domain)] * 2,
                   "plan": [_list(plan)] * 2}
        completions = [f"<FINAL>{_list(plan)}</FINAL>", f"<FINAL>{_list(Plan(tuple(bad)))}</FINAL>"]
        scores = {f.__name__: f([None] * 2, completions, **columns) for f in rewards.functions()}
        assert scores["success_reward"] == [1.0, 0.0]
        assert scores["goal_fraction_reward"][0] == 1.0 and scores["goal_fraction_reward"][1] < 1.0
        assert scores["constraint_cost"][0] == 0.0
        assert scores["lccs_reward"][0] == 1.0


def _list(plan: Plan) -> str:
    from sct_sdk.listformat import format_plan

    return format_plan(plan)


def test_a_formula_goal_survives_the_json_of_work_units():
    from sct_data.problems import problem_from_json, problem_key, problem_to_json

    problem = briefcase_task().problem
    data = problem_to_json(problem)
    assert data["goal"]["formulas"] == [
        ["forall", [["?o", "obj"]], ["and", ["atom", "at", "?o", "home"], ["not", ["atom", "in", "?o"]]]]]
    assert problem_from_json(data) == problem
    # a STRIPS goal has no 'formulas' key (its key, and so duplicate detection, is unchanged)
    strips = Problem("p", "briefcase", problem.objects, problem.init, Condition((A("at", "a", "home"),)))
    assert "formulas" not in problem_to_json(strips)["goal"]
    assert problem_key(strips) != problem_key(problem)


def test_random_walks_and_plan_traces_on_adl_domains(sct):
    from sct_data.traces import PlanTracer
    from sct_data.walk import RandomWalkFamily

    for task in (briefcase_task(), derived_blocks_task()):
        family = RandomWalkFamily(task.domain, (task.problem,), max_length=6, scramble=3, sct=sct)
        drawn = family.draw(random.Random(1), 3)
        problem, plan = drawn.problem, drawn.plan
        atoms = set(problem.init) | set(problem.goal.positive)
        assert not any(a.predicate.startswith("@") or a.predicate in task.domain.derived for a in atoms)
        sampled = Task(task.domain, problem)
        assert sct.validate(sampled, plan).success
        trace = PlanTracer().trace(sampled, plan)
        assert len(trace.steps) == len(plan)
        assert "@" not in SymbolicCotWriter().write(sampled, plan, trace)

"""The metric definitions of docs/metrics.md, checked on its worked examples."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from sct_sdk.metrics import (
    GoalLiterals,
    goal_fraction,
    goal_reached,
    mean_progress_score,
    progress_score,
    success_rate,
)
from sct_sdk.model import Atom, Condition


def atoms(text: str) -> frozenset[Atom]:
    """``"(on a b) (clear a)"`` -> the set of atoms."""
    out = []
    for chunk in text.replace(")", "").split("(")[1:]:
        predicate, *args = chunk.split()
        out.append(Atom(predicate, tuple(args)))
    return frozenset(out)


TOWER = Condition(positive=(Atom("on", ("a", "b")), Atom("on", ("b", "c"))))


@pytest.mark.parametrize(
    ("state", "fraction", "progress", "reached"),
    [
        ("(on a b) (on b c) (ontable c) (clear a) (handempty)", 1.0, 1.0, True),
        ("(on a b) (ontable b) (ontable c) (clear a) (clear c) (handempty)", 0.5, 0.5, False),
        ("(on c a) (on a b) (ontable b) (clear c) (handempty)", 0.5, 1 / 3, False),
        ("(ontable a) (ontable b) (ontable c) (clear a) (clear b) (clear c) (handempty)", 0.0, 0.0, False),
    ],
)
def test_blocksworld_table_of_the_docs(state, fraction, progress, reached):
    x = atoms(state)
    assert goal_fraction(x, TOWER) == pytest.approx(fraction)
    assert progress_score(x, TOWER) == pytest.approx(progress)
    assert goal_reached(x, TOWER) is reached


def test_plain_jaccard_would_penalise_a_reached_goal():
    x = atoms("(on a b) (on b c) (ontable c) (clear a) (handempty)")
    plain = len(x & set(TOWER.positive)) / len(x | set(TOWER.positive))
    assert plain == pytest.approx(0.4)
    assert progress_score(x, TOWER) == 1.0


def test_negative_goal_literals():
    goal = Condition(positive=(Atom("on", ("a", "b")),), negative=(Atom("clear", ("b",)),))
    good = atoms("(on a b) (clear a) (ontable b)")
    bad = atoms("(on a b) (clear a) (clear b)")
    assert (goal_fraction(good, goal), progress_score(good, goal), goal_reached(good, goal)) == (1.0, 1.0, True)
    assert (goal_fraction(bad, goal), progress_score(bad, goal), goal_reached(bad, goal)) == (0.5, 0.5, False)
    assert GoalLiterals.of(goal).missing(bad) == ("(not (clear b))",)


def test_negated_atom_of_a_goal_predicate_also_counts_as_extra():
    goal = Condition(positive=(Atom("on", ("a", "b")),), negative=(Atom("on", ("c", "d")),))
    x = atoms("(on a b) (on c d)")
    # X' = {(on a b), (on c d)}, G = {(on a b), not (on c d)}: 1 shared of 3 literals in all
    assert progress_score(x, goal) == pytest.approx(1 / 3)
    assert goal_fraction(x, goal) == 0.5


def test_empty_goal_scores_one_everywhere():
    for x in (frozenset(), atoms("(on a b) (clear a)")):
        assert (goal_fraction(x, Condition()), progress_score(x, Condition()), goal_reached(x, Condition())) == (
            1.0,
            1.0,
            True,
        )


def test_goal_equalities_are_static_literals():
    true_eq = Condition(positive=(Atom("on", ("a", "b")),), not_equal=(("a", "b"),))
    false_eq = Condition(positive=(Atom("on", ("a", "b")),), equal=(("a", "b"),))
    x = atoms("(on a b)")
    assert (goal_fraction(x, true_eq), progress_score(x, true_eq), goal_reached(x, true_eq)) == (1.0, 1.0, True)
    assert (goal_fraction(x, false_eq), progress_score(x, false_eq), goal_reached(x, false_eq)) == (0.5, 0.5, False)
    assert GoalLiterals.of(false_eq).missing(x) == ("(= a b)",)


def test_duplicate_goal_literals_count_once():
    doubled = Condition(positive=(Atom("on", ("a", "b")), Atom("on", ("a", "b")), Atom("on", ("b", "c"))))
    x = atoms("(on a b)")
    assert goal_fraction(x, doubled) == 0.5
    assert GoalLiterals.of(doubled).missing(x) == ("(on b c)",)


def test_missing_lists_goal_order():
    goal = GoalLiterals.of(Condition(positive=(Atom("on", ("b", "c")), Atom("on", ("a", "b")))))
    assert goal.missing(frozenset()) == ("(on b c)", "(on a b)")
    assert goal.size == 2


def test_suite_aggregates():
    results = [SimpleNamespace(success=s, progress_score=p) for s, p in [(True, 1.0), (False, 0.25), (False, 0.5)]]
    assert success_rate(results) == pytest.approx(1 / 3)
    assert mean_progress_score(results) == pytest.approx(1.75 / 3)
    assert success_rate([]) == 0.0 and mean_progress_score([]) == 0.0

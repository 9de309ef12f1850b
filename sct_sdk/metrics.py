"""The paper's plan-quality metrics (App. B, "Evaluation Metric Details"; eq. 2) as pure functions.

A goal is a conjunction of literals ``G``: positive atoms, negative atoms and ground
(in)equalities.  For a state ``X`` (a set of true atoms, closed world):

- ``goal_fraction(X, G) = |{l in G : X |= l}| / |G|``: the RL reward ``R`` of eq. (2);
- ``progress_score(X, G)``: the Jaccard similarity ``|X' ∩ G| / |X' ∪ G|`` where ``X'`` is ``X``
  seen through the goal: its atoms of the predicates that occur positively in ``G``, plus the
  negative goal literals ``X`` satisfies, plus the (in)equalities of ``G`` that hold.  Atoms
  of other predicates (static facts, bookkeeping) never dilute the score;
- ``goal_reached(X, G)``: every literal of ``G`` holds.

An empty goal is reached by every state and scores 1.0 on both measures.  ``docs/metrics.md``
gives the definitions with worked examples; the validator applies them to the state
before the first invalid step.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Iterable

from .model import Atom, Condition, State

if TYPE_CHECKING:
    from .validators import ValidationResult


@dataclass(frozen=True)
class GoalLiterals:
    """A goal compiled once for scoring many states (duplicate literals count once)."""

    positive: frozenset[Atom]
    negative: frozenset[Atom]
    #: the goal's (in)equality literals that hold (they are static: the same in every state).
    static_true: int
    #: the goal's (in)equality literals that fail, in PDDL syntax.
    static_false: tuple[str, ...]
    #: predicates of the positive goal atoms: the part of a state the progress score looks at.
    predicates: frozenset[str]
    #: every atom literal in goal order, ``(atom, negated, PDDL text)``, for listing the missing ones.
    ordered: tuple[tuple[Atom, bool, str], ...]

    @classmethod
    def of(cls, goal: Condition) -> "GoalLiterals":
        equalities = [(f"(= {x} {y})", x == y) for x, y in dict.fromkeys(goal.equal)]
        equalities += [(f"(not (= {x} {y}))", x != y) for x, y in dict.fromkeys(goal.not_equal)]
        positive = tuple(dict.fromkeys(goal.positive))
        negative = tuple(dict.fromkeys(goal.negative))
        return cls(
            positive=frozenset(positive),
            negative=frozenset(negative),
            static_true=sum(holds for _, holds in equalities),
            static_false=tuple(text for text, holds in equalities if not holds),
            predicates=frozenset(a.predicate for a in positive),
            ordered=tuple((a, False, str(a)) for a in positive) + tuple((a, True, f"(not {a})") for a in negative),
        )

    @property
    def size(self) -> int:
        """Number of distinct goal literals."""
        return len(self.positive) + len(self.negative) + self.static_true + len(self.static_false)

    def holding(self, state: State) -> int:
        """How many goal literals hold in ``state``."""
        return len(self.positive & state) + len(self.negative - state) + self.static_true

    def reached(self, state: State) -> bool:
        return not self.static_false and self.positive <= state and state.isdisjoint(self.negative)

    def fraction(self, state: State) -> float:
        size = self.size
        return self.holding(state) / size if size else 1.0

    def progress(self, state: State) -> float:
        size = self.size
        if not size:
            return 1.0
        predicates = self.predicates
        in_view = sum(1 for a in state if a.predicate in predicates) if predicates else 0
        extra = in_view - len(self.positive & state)  # atoms of goal predicates the goal does not ask for
        return self.holding(state) / (size + extra)

    def missing(self, state: State) -> tuple[str, ...]:
        """The goal literals that do not hold in ``state``, in PDDL syntax and goal order."""
        absent, present = self.positive - state, self.negative & state
        if not absent and not present:
            return self.static_false
        out = [text for a, negated, text in self.ordered if a in (present if negated else absent)]
        return (*out, *self.static_false)


def _compiled(goal: Condition | GoalLiterals) -> GoalLiterals:
    return goal if isinstance(goal, GoalLiterals) else GoalLiterals.of(goal)


def goal_reached(state: State, goal: Condition | GoalLiterals) -> bool:
    """True when every goal literal holds in ``state``."""
    return _compiled(goal).reached(state)


def goal_fraction(state: State, goal: Condition | GoalLiterals) -> float:
    """Fraction of goal literals that hold in ``state`` (the paper's RL reward, eq. 2)."""
    return _compiled(goal).fraction(state)


def progress_score(state: State, goal: Condition | GoalLiterals) -> float:
    """Jaccard similarity between ``state`` (seen through the goal's predicates) and the goal."""
    return _compiled(goal).progress(state)


def success_rate(results: Iterable["ValidationResult"]) -> float:
    """Share of plans that are valid and reach their goal (0.0 for no plans)."""
    flags = [r.success for r in results]
    return sum(flags) / len(flags) if flags else 0.0


def mean_progress_score(results: Iterable["ValidationResult"]) -> float:
    """Average progress score (0.0 for no plans)."""
    scores = [r.progress_score for r in results]
    return sum(scores) / len(scores) if scores else 0.0

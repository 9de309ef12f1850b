"""The paper's plan-quality metrics (App. B, "Evaluation Metric Details"; eq. 2) as pure functions.

A goal is a conjunction of literals ``G``: positive atoms, negative atoms and ground
(in)equalities.  For a state ``X`` (a set of true atoms, closed world):

- ``goal_fraction(X, G) = |{l in G : X |= l}| / |G|``: the RL reward ``R`` of eq. (2);
- ``progress_score(X, G)``: the Jaccard similarity ``|X' ∩ G| / |X' ∪ G|`` where ``X'`` is ``X``
  seen through the goal: its atoms of the predicates that occur positively in ``G``, plus the
  negative goal literals ``X`` satisfies, plus the (in)equalities of ``G`` that hold.  Atoms
  of other predicates (static facts, bookkeeping) never dilute the score;
- ``goal_reached(X, G)``: every literal of ``G`` holds.

An ADL goal may have conjuncts that are not literals (``Condition.formulas``).  A top-level
``forall`` conjunct counts as its instances, one per binding of its variables over their types
(a conjunction in an instance counts as its parts, and an instance that is a literal joins the
literals above); every other formula conjunct (``or``, ``exists``, ``imply``, a negated
compound, an instance that is one of these) counts as one literal, true when it holds, and
does not add to the predicates the progress score looks at.  Formulas with quantifiers need
the task's objects (``objects_of``, e.g. :class:`sct_sdk.formulas.ObjectIndex`).

An empty goal is reached by every state and scores 1.0 on both measures.  ``docs/metrics.md``
gives the definitions with worked examples; the validator applies them to the state
before the first invalid step.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Iterable

from .errors import clip
from .formulas import WHY_LIMIT, ObjectsOf, bindings, holds, substitute
from .model import And, Atom, Condition, Equals, Forall, Formula, Not, State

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
    #: ground goal conjuncts that are not literals (``or``, ``exists``, ...), in goal order.
    formulas: tuple[Formula, ...] = ()
    #: the objects of each type, for the quantifiers in ``formulas``.
    objects_of: ObjectsOf | None = field(default=None, compare=False, repr=False)

    @classmethod
    def of(cls, goal: Condition, objects_of: ObjectsOf | None = None) -> GoalLiterals:
        """``goal`` compiled; ``objects_of`` lists the objects of a type (needed when the goal has
        quantifiers: a top-level ``forall`` counts as its instances, see the module docstring)."""
        positive, negative = list(goal.positive), list(goal.negative)
        equal, not_equal = list(goal.equal), list(goal.not_equal)
        formulas: list[Formula] = []
        units = {Atom: positive.append, Equals: lambda e: equal.append((e.left, e.right))}
        negated_units = {Atom: negative.append, Equals: lambda e: not_equal.append((e.left, e.right))}

        def add(f: Formula) -> None:
            cls_ = f.__class__
            if cls_ is And:
                for part in f.parts:
                    add(part)
            elif cls_ is Forall:
                for b in bindings(f.parameters, {}, objects_of):
                    add(substitute(f.body, b))
            elif cls_ in units:
                units[cls_](f)
            elif cls_ is Not and f.part.__class__ in negated_units:
                negated_units[f.part.__class__](f.part)
            else:
                formulas.append(f)

        for f in goal.formulas:
            add(f)
        equalities = [(f"(= {x} {y})", x == y) for x, y in dict.fromkeys(equal)]
        equalities += [(f"(not (= {x} {y}))", x != y) for x, y in dict.fromkeys(not_equal)]
        positive = tuple(dict.fromkeys(positive))
        negative = tuple(dict.fromkeys(negative))
        return cls(
            positive=frozenset(positive),
            negative=frozenset(negative),
            static_true=sum(holds for _, holds in equalities),
            static_false=tuple(text for text, holds in equalities if not holds),
            predicates=frozenset(a.predicate for a in positive),
            ordered=tuple((a, False, str(a)) for a in positive) + tuple((a, True, f"(not {a})") for a in negative),
            formulas=tuple(dict.fromkeys(formulas)),
            objects_of=objects_of,
        )

    @property
    def size(self) -> int:
        """Number of distinct goal literals (a formula conjunct counts as one)."""
        return len(self.positive) + len(self.negative) + self.static_true + len(self.static_false) + len(self.formulas)

    def holding(self, state: State) -> int:
        """How many goal literals hold in ``state``."""
        count = len(self.positive & state) + len(self.negative - state) + self.static_true
        if self.formulas:
            count += sum(holds(f, state, {}, self.objects_of) for f in self.formulas)
        return count

    def reached(self, state: State) -> bool:
        return (not self.static_false and self.positive <= state and state.isdisjoint(self.negative)
                and (not self.formulas or all(holds(f, state, {}, self.objects_of) for f in self.formulas)))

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
        failed = ([clip(str(f), WHY_LIMIT) for f in self.formulas if not holds(f, state, {}, self.objects_of)]
                  if self.formulas else [])
        if not absent and not present and not failed:
            return self.static_false
        out = [text for a, negated, text in self.ordered if a in (present if negated else absent)]
        return (*out, *failed, *self.static_false)


def _compiled(goal: Condition | GoalLiterals, objects_of: ObjectsOf | None = None) -> GoalLiterals:
    return goal if isinstance(goal, GoalLiterals) else GoalLiterals.of(goal, objects_of)


def goal_reached(state: State, goal: Condition | GoalLiterals, objects_of: ObjectsOf | None = None) -> bool:
    """True when every goal literal holds in ``state``."""
    return _compiled(goal, objects_of).reached(state)


def goal_fraction(state: State, goal: Condition | GoalLiterals, objects_of: ObjectsOf | None = None) -> float:
    """Fraction of goal literals that hold in ``state`` (the paper's RL reward, eq. 2)."""
    return _compiled(goal, objects_of).fraction(state)


def progress_score(state: State, goal: Condition | GoalLiterals, objects_of: ObjectsOf | None = None) -> float:
    """Jaccard similarity between ``state`` (seen through the goal's predicates) and the goal."""
    return _compiled(goal, objects_of).progress(state)


def success_rate(results: Iterable["ValidationResult"]) -> float:
    """Share of plans that are valid and reach their goal (0.0 for no plans)."""
    flags = [r.success for r in results]
    return sum(flags) / len(flags) if flags else 0.0


def mean_progress_score(results: Iterable["ValidationResult"]) -> float:
    """Average progress score (0.0 for no plans)."""
    scores = [r.progress_score for r in results]
    return sum(scores) / len(scores) if scores else 0.0

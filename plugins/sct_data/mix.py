"""The training mix: which task families, how many problems, which plan-length distribution.

The default is the paper's (App. C, "Training Data Details"): 3,048 Blocksworld Hard,
2,038 Reorder and 719 Align training problems, with 340, 227 and 80 more held out (an
evaluation ratio of 0.1).  These counts sum to 5,805; the paper states 5,807 in total.  Hard's optimal lengths follow 6:2:1:1 over the intervals 0-10,
10-20, 20-30 and 30+ (up to 60).  The paper gives no distribution for the other two; here
Reorder follows the Classic training distribution (lengths ~ N(10, 4) in 1-20, section 5
"Training Data") and Align Hard's 6:2:1:1 up to 60.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, replace

from sct_sdk.errors import SctError
from sct_sdk.suites import PAPER_BUCKETS

PAPER_WEIGHTS = (6, 2, 1, 1)
#: how a mix entry's optimal lengths are drawn (``MixEntry``)
DISTRIBUTIONS = ("weighted", "normal", "natural")


@dataclass(frozen=True)
class WalkSource:
    """Random-walk problems of a PDDL domain from seed problems (texts, so they travel as JSON)."""

    domain_pddl: str
    problems_pddl: tuple[str, ...]
    scramble: int = 10
    goal: str = "changed"


@dataclass(frozen=True)
class MixEntry:
    """One task type of the mix.

    Problems come from the task families of the registered suite ``suite`` (a plugin's
    domain-specific generator, drawn with the training seed, never the suite's own tasks) or
    from ``walk``.  ``weights`` share the tasks among the paper's buckets (smooth weighted
    round robin: every prefix of the indices is as close to the ratio as integers allow);
    ``distribution="normal"`` draws lengths ``round(N(mean, sd))`` instead, ``"natural"`` takes
    the lengths the families draw (within ``[min_length, max_length]``; e.g. ``bw-small``'s).
    """

    name: str
    train: int
    held_out: int
    suite: str | None = None
    walk: WalkSource | None = None
    distribution: str = "weighted"
    weights: tuple[int, ...] = PAPER_WEIGHTS
    min_length: int = 1
    max_length: int = 60
    mean: float = 10.0
    sd: float = 4.0

    def __post_init__(self) -> None:
        if (self.suite is None) == (self.walk is None):
            raise SctError(f"mix entry '{self.name}': give exactly one of a suite's families or a random walk")
        if self.distribution not in DISTRIBUTIONS:
            raise SctError(f"mix entry '{self.name}': unknown distribution '{self.distribution}'")
        if len(self.weights) != len(PAPER_BUCKETS) or any(w < 0 for w in self.weights) or not any(self.weights):
            raise SctError(f"mix entry '{self.name}': weights need {len(PAPER_BUCKETS)} non-negative integers, "
                           f"one per bucket ({', '.join(b.label for b in PAPER_BUCKETS)}), not all 0")
        if self.train < 0 or self.held_out < 0:
            raise SctError(f"mix entry '{self.name}': counts cannot be negative")

    @property
    def total(self) -> int:
        return self.train + self.held_out

    @property
    def effective_weights(self) -> tuple[int, ...]:
        """``weights`` with 0 for the buckets that ``[min_length, max_length]`` does not reach."""
        out = tuple(w if b.lo <= self.max_length and (b.hi is None or b.hi > self.min_length) else 0
                    for w, b in zip(self.weights, PAPER_BUCKETS))
        if not any(out):
            raise SctError(f"mix entry '{self.name}': no bucket with a weight overlaps the optimal lengths "
                           f"[{self.min_length}, {self.max_length}]")
        return out

    def bucket_label(self, index: int) -> str:
        """The bucket of task ``index`` under the weights (smooth weighted round robin)."""
        return PAPER_BUCKETS[_round_robin(self.effective_weights, index)].label


@dataclass(frozen=True)
class Mix:
    """Entries, a seed, and which evaluation suites the problems must not repeat."""

    name: str
    entries: tuple[MixEntry, ...]
    seed: int = 0
    #: evaluation suites (and their seeds) whose tasks no problem may equal; ``None``: every
    #: registered suite that shares a domain with the mix, seed 0.
    exclude: tuple[tuple[str, int], ...] | None = None

    def entry(self, name: str) -> MixEntry:
        for e in self.entries:
            if e.name == name:
                return e
        raise SctError(f"mix '{self.name}' has no entry '{name}'")

    @property
    def train(self) -> int:
        return sum(e.train for e in self.entries)

    @property
    def held_out(self) -> int:
        return sum(e.held_out for e in self.entries)

    def scaled(self, train: int, held_out_ratio: float | None = None) -> Mix:
        """The same mix with ``train`` training problems, shared as the entries' training counts
        are (largest remainder); held out: the entries' own ratio, or ``held_out_ratio`` of all."""
        if train < 1:
            raise SctError("the number of training problems must be at least 1")
        if held_out_ratio is not None and not 0 <= held_out_ratio < 1:
            raise SctError(f"held-out ratio {held_out_ratio} is not in [0, 1)")
        counts = _largest_remainder(train, [e.train for e in self.entries])
        entries = []
        for e, n in zip(self.entries, counts):
            if held_out_ratio is None:
                held = round(n * e.held_out / e.train) if e.train else 0
            else:
                held = round(n * held_out_ratio / (1 - held_out_ratio))
            entries.append(replace(e, train=n, held_out=held))
        return replace(self, entries=tuple(entries))

    def split_of(self, entry: MixEntry) -> dict[int, str]:
        """Per task index of ``entry``: ``"train"`` or ``"held_out"``.  The ``held_out`` indices
        are those whose id has the smallest SHA-256 (with the mix seed): a hash of the id,
        known before any problem is drawn, and exact in count."""
        ranked = sorted(range(entry.total), key=lambda i: _hash(f"{self.seed}:{task_id(entry.name, i)}"))
        held = set(ranked[: entry.held_out])
        return {i: ("held_out" if i in held else "train") for i in range(entry.total)}


def held_out_for(train: int, share: float) -> int:
    """How many problems to hold out beside ``train`` training ones so that they are ``share`` of all."""
    return round(train * share / (1 - share))


def task_id(entry: str, index: int) -> str:
    """The id of task ``index`` of mix entry ``entry`` (also the dataset row's ``id``)."""
    return f"{entry}-{index:05d}"


def _hash(text: str) -> str:
    return hashlib.sha256(text.encode()).hexdigest()


def _round_robin(weights: tuple[int, ...], index: int) -> int:
    period = sum(weights)
    current = [0] * len(weights)
    pick = 0
    for _ in range(index % period + 1):
        for k, w in enumerate(weights):
            current[k] += w
        pick = max(range(len(weights)), key=lambda k: (current[k], -k))
        current[pick] -= period
    return pick


def _largest_remainder(total: int, weights: list[int]) -> list[int]:
    whole = sum(weights)
    if whole == 0:
        raise SctError("the mix has no training problems to scale")
    exact = [total * w / whole for w in weights]
    counts = [int(x) for x in exact]
    order = sorted(range(len(weights)), key=lambda k: (-(exact[k] - counts[k]), k))
    for k in order[: total - sum(counts)]:
        counts[k] += 1
    return counts


PAPER_MIX = Mix(
    "paper",
    (
        MixEntry("hard", train=3048, held_out=340, suite="bw-hard"),
        MixEntry("reorder", train=2038, held_out=227, suite="bw-hard-reorder", distribution="normal",
                 min_length=1, max_length=20),
        MixEntry("align", train=719, held_out=80, suite="bw-align"),
    ),
)

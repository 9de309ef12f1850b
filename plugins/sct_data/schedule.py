"""One run of a build: which work units to send, in what order, and when the build is done.

The dataset is decided by :class:`Acceptance` from the logged records alone; the rest of this
module only decides what to compute next.  Draws come first (the keys of the evaluation
suites before them); a draw that repeats an accepted problem or an evaluation task gets its
next draw at once (prefetched), so acceptance rarely waits for a round trip.
While acceptance is still running, example units leave one worker free for draws.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError

from .config import BuildConfig
from .mix import MixEntry
from .units import example_id, keys_id, run_unit, sample_id

if TYPE_CHECKING:
    from sct_sdk import Sct

#: draws of one task before its duplicates are declared unavoidable.
MAX_ATTEMPTS = 200
#: records per work unit, by kind (fewer, larger units keep the scheduling cost low).
CHUNK = {"keys": 50, "sample": 16, "example": 16}
#: an example unit stops growing at this many plan steps (long problems cost the most).
EXAMPLE_STEPS = 120
#: further draws of a task sent together when acceptance waits for it (a draw that surely
#: repeats an accepted problem is followed by one draw, sent before acceptance gets there).
REDRAWS = 4


def _chunks(items: list, size: int) -> Iterator[list]:
    for k in range(0, len(items), size):
        yield items[k:k + size]


def _example_chunks(records: list[dict]) -> Iterator[list[dict]]:
    """Accepted draws in units of at most ``CHUNK["example"]`` records or ``EXAMPLE_STEPS`` plan steps."""
    chunk, steps = [], 0
    for r in records:
        chunk.append(r)
        steps += r["optimal_length"]
        if len(chunk) >= CHUNK["example"] or steps >= EXAMPLE_STEPS:
            yield chunk
            chunk, steps = [], 0
    if chunk:
        yield chunk


def acceptance_order(mix) -> list[tuple[MixEntry, int]]:
    """The order tasks take their draws: entries in mix order, each with its held-out tasks
    first (by index), then its training tasks.  The held-out split thus follows the
    generator's own distribution, and the repeats that small problem spaces force (3-block
    stacks run out fast) fall on the training split."""
    order = []
    for entry in mix.entries:
        split = mix.split_of(entry)
        order += [(entry, i) for i in range(entry.total) if split[i] == "held_out"]
        order += [(entry, i) for i in range(entry.total) if split[i] == "train"]
    return order


@dataclass
class Acceptance:
    """Accepts draws in order; ``advance`` stops at a draw not yet made.

    Task ``i`` takes its first draw whose key is not ``forbidden`` (an evaluation task) and not
    taken by an earlier task: a pure function of the records, whatever order they came in.
    With ``repeats``, a training task (its position not in ``held``) may repeat an earlier
    training task, never a held-out one.
    """

    order: list[tuple[MixEntry, int]]
    held: frozenset = frozenset()  # positions of held-out tasks
    repeats: bool = False
    pos: int = 0
    attempt: int = 0
    taken: set = field(default_factory=set)
    held_keys: set = field(default_factory=set)
    accepted: list = field(default_factory=list)

    def rejects(self, position: int, key: str, forbidden: set) -> bool:
        """Whether task ``position`` must draw again when its draw has ``key``."""
        if key in forbidden or key in self.held_keys:
            return True
        return key in self.taken and (position in self.held or not self.repeats)

    def advance(self, records: dict, forbidden: set) -> tuple[str, int, int] | None:
        """Accept what the records allow; the (entry, index, attempt) waited for, or None when done."""
        while self.pos < len(self.order):
            entry, index = self.order[self.pos]
            record = records.get(sample_id(entry.name, index, self.attempt))
            if record is None:
                return entry.name, index, self.attempt
            if self.rejects(self.pos, record["key"], forbidden):
                self.attempt += 1
                if self.attempt >= MAX_ATTEMPTS:
                    raise SctError(f"mix entry '{entry.name}', task {index}: {MAX_ATTEMPTS} draws in a row repeat "
                                   "problems already in the dataset or in an evaluation suite; ask for fewer "
                                   "problems in this length range")
                continue
            self.taken.add(record["key"])
            if self.pos in self.held:
                self.held_keys.add(record["key"])
            self.accepted.append(record)
            self.pos += 1
            self.attempt = 0
        return None


class BuildRun:
    """Sends the missing work units of a build to an executor until every row is logged,
    reporting progress as ``sct``'s events."""

    def __init__(self, sct: "Sct", config: BuildConfig, config_json: dict, log, excluded: list[tuple[str, int, int]],
                 executor):
        self.sct, self.config_json, self.log, self.executor = sct, config_json, log, executor
        self.cot = config.cot
        mix = config.mix
        self.order = acceptance_order(mix)
        self.position = {(e.name, i): p for p, (e, i) in enumerate(self.order)}
        self.key_ids = [keys_id(s, seed, i) for s, seed, n in excluded for i in range(n)]
        self.workers = max(1, getattr(executor, "workers", 1))
        self.window = 2 * self.workers
        splits = {e.name: mix.split_of(e) for e in mix.entries}
        held = frozenset(p for p, (e, i) in enumerate(self.order) if splits[e.name][i] == "held_out")
        self.acceptance = Acceptance(self.order, held, config.repeats)
        self.forbidden: set | None = None
        self.in_flight: dict[Future, list[str]] = {}
        self.flying: set[str] = set()
        self.requested: dict[int, int] = {}  # task position -> draws asked for so far
        self.draws: list[tuple] = []  # keys and draw units, popped from the end
        for s, seed, n in reversed(excluded):
            missing = [i for i in range(n) if keys_id(s, seed, i) not in log]
            self.draws += [("keys", s, seed, c) for c in reversed(list(_chunks(missing, CHUNK["keys"])))]
        self.draws[:0] = [("sample", e.name, c) for e in reversed(mix.entries) for c in reversed(list(
            _chunks([(i, 0) for i in range(e.total) if sample_id(e.name, i, 0) not in log], CHUNK["sample"])))]
        self.examples: list[tuple] = []  # example units, in order
        self.examples_queued = 0
        self.examples_flying = 0
        self.examples_done = sum(1 for key in log.records if key.startswith("example/"))

    # --- what to send ------------------------------------------------------------------------
    def _send(self, unit: tuple, ids: list[str]) -> None:
        self.in_flight[self.executor.submit(run_unit, self.config_json, unit)] = ids
        self.flying.update(ids)
        if unit[0] == "example":
            self.examples_flying += 1

    def _redraw(self, entry: str, index: int, attempt: int, count: int = 1) -> None:
        """Ask for ``count`` draws ``attempt ..`` of a task (those not logged, in flight or asked for)."""
        position = self.position[(entry, index)]
        start = max(attempt, self.requested.get(position, 1))
        if start > attempt:
            return
        stop = min(start + count, MAX_ATTEMPTS)
        draws = [(index, a) for a in range(start, stop) if sample_id(entry, index, a) not in self.log]
        self.requested[position] = stop
        if draws:
            self._send(("sample", entry, draws), [sample_id(entry, index, a) for _, a in draws])

    def _note_draw(self, record: dict) -> None:
        """Prefetch the next draws of a task whose draw repeats an earlier task's or an evaluation task."""
        position = self.position.get((record["entry"], record["index"]))
        if position is None:
            return
        newest = record["attempt"] + 1 == self.requested.get(position, 1)
        if position < self.acceptance.pos or not newest:
            return  # decided already, or later draws of this task are on their way
        if self.acceptance.rejects(position, record["key"], self.forbidden or set()):
            self._redraw(record["entry"], record["index"], record["attempt"] + 1)  # surely rejected

    def _accept(self) -> tuple | None:
        if self.forbidden is None:
            if not all(k in self.log for k in self.key_ids):
                return ("keys",)
            self.forbidden = {self.log.records[k]["key"] for k in self.key_ids}
        waiting = self.acceptance.advance(self.log.records, self.forbidden)
        if waiting is not None and waiting[2] > 0 and sample_id(*waiting) not in self.flying:
            self._redraw(*waiting, count=REDRAWS)  # acceptance waits: several at once
        ready = self.acceptance.accepted[self.examples_queued:]
        self.examples_queued = len(self.acceptance.accepted)
        todo = [r for r in ready if example_id(r["entry"], r["index"]) not in self.log]
        self.examples.extend(("example", c) for c in _example_chunks(todo))
        return waiting

    def _fill(self, accepting: bool) -> None:
        while self.draws and len(self.in_flight) < self.window:
            unit = self.draws.pop()
            self._send(unit, _unit_ids(unit))
        limit = max(1, self.workers - 1) if accepting else self.window
        while self.examples and len(self.in_flight) < self.window and self.examples_flying < limit:
            unit = self.examples.pop(0)
            self._send(unit, _unit_ids(unit))

    # --- the loop ----------------------------------------------------------------------------
    def run(self) -> list[dict]:
        """Run to the end; the accepted draws, in dataset order."""
        total = len(self.order)
        problems = self.sct.progress("drawing problems", total)
        examples = self.sct.progress(f"writing examples ({self.cot})", total)
        try:
            while True:
                waiting = self._accept()
                self._fill(accepting=waiting is not None)
                problems.update(len(self.acceptance.accepted))
                if not self.in_flight:
                    if waiting is None:
                        problems.finish()
                        examples.finish()
                        return self.acceptance.accepted
                    raise SctError("internal error: the build waits for records no unit will write")
                done, _ = wait(list(self.in_flight), return_when=FIRST_COMPLETED)
                for future in done:
                    self._finish(future)
                examples.update(self.examples_done)
        finally:
            for future in self.in_flight:
                future.cancel()

    def _finish(self, future: Future) -> None:
        ids = self.in_flight.pop(future)
        self.flying.difference_update(ids)
        records = future.result()
        self.log.extend(records)
        if ids and ids[0].startswith("example/"):
            self.examples_flying -= 1
            self.examples_done += len(ids)
        for record in records:
            if record["id"].startswith("sample/"):
                self._note_draw(record)


def _unit_ids(unit: tuple) -> list[str]:
    kind = unit[0]
    if kind == "keys":
        return [keys_id(unit[1], unit[2], i) for i in unit[3]]
    if kind == "sample":
        return [sample_id(unit[1], i, a) for i, a in unit[2]]
    return [example_id(r["entry"], r["index"]) for r in unit[1]]

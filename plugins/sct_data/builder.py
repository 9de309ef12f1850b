"""``DatasetBuilder``: runs the work units of a build in parallel and resumes after a crash.

Every record a unit returns is appended to ``log.jsonl`` (a ``ResultLog``) as soon as the
unit finishes.  What the dataset holds is a pure function of those records:

1. the keys of the evaluation suites' tasks are collected;
2. the draws are accepted in a fixed order (entries in mix order; each entry's held-out tasks
   first, then its training tasks, each by index; ``schedule.acceptance_order``): task
   ``i`` takes its first draw (attempt 0, 1, ...) whose problem equals no evaluation task and
   no problem accepted before it, so no problem appears twice in the dataset, across splits,
   or in an evaluation suite (with ``repeats``, training problems may repeat one another);
3. each accepted draw becomes a row.

A build killed at any moment and started again reruns only the units whose records are
missing, and ends with the same rows, each exactly once.  Progress goes out as the events of
the builder's ``Sct`` (``drawing problems``, ``writing examples (<cot>)``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sct_sdk.errors import SctError
from sct_sdk.files import claim_folder
from sct_sdk.resultlog import ResultLog

from .config import BuildConfig
from .mix import Mix
from .units import WorkerContext, context_for, entry_suite, example_id, registered_suite

if TYPE_CHECKING:
    from sct_sdk import Sct


def exclusions(ctx: WorkerContext, mix: Mix) -> list[tuple[str, int, int]]:
    """(suite, seed, number of tasks) of every evaluation suite the problems must not repeat."""
    if mix.exclude is not None:
        return [(name, seed, registered_suite(ctx.sct, name).default_n) for name, seed in mix.exclude]
    domains = set(ctx.domains)
    return sorted((suite.name, 0, suite.default_n) for suite in ctx.sct.suites
                  if {f.removesuffix(".pddl") for f in suite.domain_files} & domains)


@dataclass
class BuildResult:
    """The rows of a finished build (in dataset order) and what it did."""

    out: Path
    rows: list[dict]
    rejected: list[dict]
    resumed: int
    rerolled: int
    files: dict[str, str]


class DatasetBuilder:
    """Builds ``config`` into the folder ``out`` with the plugins of ``sct`` and ``executor``
    (see ``executors``)."""

    def __init__(self, sct: "Sct", config: BuildConfig, out: str | Path, executor=None, plot: bool = True):
        from .executors import InlineExecutor

        self.sct = sct
        self.config = config
        self.out = Path(out)
        self.executor = executor or InlineExecutor()
        self.config_json = config.to_json()
        self.plot = plot

    def preflight(self) -> WorkerContext:
        """Load everything the workers need and check the request (``SctError`` on bad input)."""
        registered = {getattr(plugin, "__name__", None) for plugin in self.sct.pm.get_plugins()}
        missing = [name for name in self.config.plugins if name not in registered]
        if missing:  # workers started afresh would load them, the builder and forked workers would not
            raise SctError(f"BuildConfig.plugins: {', '.join(missing)} not registered on the Sct that builds the data; "
                           "make it with Sct(create_plugin_manager(plugins=[...]))")
        ctx = context_for(self.config, self.sct)  # workers forked from here inherit it
        for entry in self.config.mix.entries:
            _ = entry.effective_weights  # raises when no weighted bucket is reachable
            try:
                for index in range(sum(entry.weights)):
                    entry_suite(ctx, entry, index, 0)  # raises on a length range no family reaches
            except SctError as exc:
                reason = str(exc).split(": ", 1)[-1]
                raise SctError(f"mix entry '{entry.name}': impossible length target: {reason}") from None
        return ctx

    def build(self) -> BuildResult:
        from .schedule import BuildRun

        ctx = self.preflight()
        claim_folder(self.out, "data.json", {"config": self.config_json},
                     "holds a build with other options; choose another --out or the same options")
        log = ResultLog(self.out / "log.jsonl")
        resumed = len(log)
        run = BuildRun(self.sct, self.config, self.config_json, log, exclusions(ctx, self.config.mix), self.executor)
        return self._result(log, run.run(), resumed)

    def _result(self, log: ResultLog, accepted: list[dict], resumed: int) -> BuildResult:
        from .output import ordered_row, write_outputs

        rows, rejected = [], []
        splits = {e.name: self.config.mix.split_of(e) for e in self.config.mix.entries}
        for record in accepted:
            example = log.records[example_id(record["entry"], record["index"])]
            if example["attempt"] != record["attempt"]:
                raise SctError(f"{self.out / 'log.jsonl'}: the row of {record['entry']} task {record['index']} was "
                               "made from another draw than this build accepts; the log belongs to another build")
            if example["status"] != "ok":
                rejected.append(example)
                continue
            rows.append(ordered_row({**example["row"], "split": splits[record["entry"]][record["index"]]}))
        rerolled = sum(r["attempt"] for r in accepted)
        files = write_outputs(self.out, rows, self.plot)
        return BuildResult(self.out, rows, rejected, resumed, rerolled, files)


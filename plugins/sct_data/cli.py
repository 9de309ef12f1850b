"""``sct data build``: the training dataset, with progress on stderr, a summary table and a PNG."""

from __future__ import annotations

import json
import time
from pathlib import Path

import click

from sct_sdk.errors import SctError
from sct_sdk.prompts import DEFAULT_PROMPT_STYLE, PROMPT_STYLES
from sct_sdk.suites import PAPER_BUCKETS

from .domain_mix import (
    DEFAULT_GOAL,
    DEFAULT_HELD_OUT,
    DEFAULT_MAX_LENGTH,
    DEFAULT_N,
    DEFAULT_SCRAMBLE,
    single_domain_mix,
)
from .executors import EXECUTORS


@click.group("data")
def data_group() -> None:
    """Training data: sample problems, plan them, write chain-of-thought chat datasets."""


def _weights(text: str) -> tuple[int, ...]:
    try:
        weights = tuple(int(x) for x in text.split(":"))
    except ValueError:
        raise SctError(f"--buckets '{text}' is not four integers such as 6:2:1:1") from None
    if len(weights) != 4:
        raise SctError(f"--buckets '{text}' needs four weights (0-10:10-20:20-30:30+), e.g. 6:2:1:1")
    return weights


@data_group.command("build")
@click.option("--domain", default=None, help="A built-in domain or a PDDL file [default: the paper's Blocksworld mix].")
@click.option("--problem", "problems", multiple=True, type=click.Path(dir_okay=False),
              help="Seed problem for random walks (repeatable).")
@click.option("--sampler", type=click.Choice(["auto", "generator", "random-walk"]), default="auto", show_default=True,
              help="A plugin's domain-specific generator, or random walks from seed problems.")
@click.option("--n", "n", type=click.IntRange(min=1), default=None,
              help="Training problems [default: 5,805 for the paper mix (its per-type counts; the paper says 5,807), "
                   f"else {DEFAULT_N:,}].")
@click.option("--held-out", type=click.FloatRange(0, 1, max_open=True), default=None,
              help="Held-out share of all problems [default: the paper's counts, else 0.1].")
@click.option("--cot", metavar="NAME", default="symbolic", show_default=True,
              help="A registered CoT writer for the assistant turn (built-in: symbolic, symbol-only, compact, llm); "
                   "'none' for plan-only targets, 'tool-critique' for check_plan tool conversations.")
@click.option("--model", default=None, help="Language model of the 'llm' CoT writer.")
@click.option("--planner", default="gbfs", show_default=True, help="Planner of the sub-optimal/diverse plans.")
@click.option("--suboptimal", type=click.FloatRange(0, 1), default=0.25, show_default=True,
              help="Share of problems whose target is the planner's plan.")
@click.option("--buckets", default="6:2:1:1", show_default=True, help="Weights of lengths 0-10:10-20:20-30:30+ (--domain).")
@click.option("--min-length", type=click.IntRange(min=1), default=1, show_default=True, help="Least optimal length (--domain).")
@click.option("--max-length", type=click.IntRange(min=1), default=DEFAULT_MAX_LENGTH, show_default=True,
              help="Greatest optimal length (--domain).")
@click.option("--scramble", type=click.IntRange(min=0), default=DEFAULT_SCRAMBLE, show_default=True,
              help="Random-walk steps that scramble a seed problem's initial state.")
@click.option("--goal", type=click.Choice(["changed", "complete"]), default=DEFAULT_GOAL, show_default=True,
              help="Random-walk goals: the atoms the walk made true, or its whole end state.")
@click.option("--rephrase", is_flag=True, help="Paraphrase the problem setting in each user prompt.")
@click.option("--prompt-style", type=click.Choice(list(PROMPT_STYLES)), default=DEFAULT_PROMPT_STYLE, show_default=True,
              help="How the user turn puts the task: the paper's prompt, or 'compact' (the states only).")
@click.option("--suite", "suite", default=None,
              help="With --domain: the registered suite whose task families draw the problems [default: the domain's first].")
@click.option("--natural-lengths", is_flag=True,
              help="With --domain and a suite: lengths as the families draw them, not by --buckets.")
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed (same seed, same dataset).")
@click.option("--workers", type=click.IntRange(min=1), default=None, help="Worker processes [default: CPU count].")
@click.option("--executor", type=click.Choice(EXECUTORS), default="process", show_default=True,
              help="Local worker processes, or Ray tasks (pip install 'sct[ray]').")
@click.option("--out", type=click.Path(file_okay=False), default=None, help="Output folder [default: data/NAME].")
@click.option("--no-plot", is_flag=True, help="Do not write distribution.png.")
@click.option("--json", "as_json", is_flag=True, help="Print the build summary as JSON.")
def build_command(domain, problems, sampler, n, held_out, cot, model, planner, suboptimal, buckets, min_length,
                  max_length, scramble, goal, rephrase, prompt_style, suite, natural_lengths, seed, workers, executor,
                  out, no_plot, as_json) -> None:
    """Build a training dataset: chat rows (system, user, assistant CoT + <FINAL>plan</FINAL>)
    with the columns reward functions need, as JSONL and Parquet.

    An interrupted build resumes when run again with the same options.
    Exit status: 0 built, 2 bad input (unknown suite, domain or CoT writer, unsolvable domain, impossible
    length target).
    """
    from dataclasses import replace

    from sct_sdk import default_sct
    from sct_sdk.progress import show_progress

    from .builder import DatasetBuilder
    from .config import BuildConfig
    from .executors import make_executor
    from .mix import PAPER_MIX

    weights = _weights(buckets)
    sct = default_sct()
    if domain is None:
        if problems or suite or natural_lengths:
            raise SctError(f"{'--problem' if problems else '--suite' if suite else '--natural-lengths'} needs --domain")
        mix = replace(PAPER_MIX, seed=seed).scaled(n or PAPER_MIX.train, held_out)
    else:
        mix = single_domain_mix(sct, domain=domain, problems=problems, sampler=sampler, n=n or DEFAULT_N,
                                held_out=DEFAULT_HELD_OUT if held_out is None else held_out, weights=weights,
                                min_length=min_length, max_length=max_length, seed=seed, scramble=scramble, goal=goal,
                                suite=suite, distribution="natural" if natural_lengths else "weighted")
    config = BuildConfig(mix=mix, cot=cot, model=model, planner=planner, suboptimal=suboptimal, rephrase=rephrase,
                         prompt_style=prompt_style)
    out_dir = Path(out) if out is not None else Path("data") / mix.name
    console = _stderr()
    started = time.perf_counter()
    runner = make_executor(executor, workers)
    try:
        with show_progress(sct, console):
            result = DatasetBuilder(sct, config, out_dir, runner, plot=not no_plot).build()
    finally:
        runner.shutdown()
    elapsed = time.perf_counter() - started
    summary = _summary(result, mix, elapsed, executor, getattr(runner, "workers", 1))
    _print_summary(console, summary)
    click.echo(json.dumps(summary, indent=2) if as_json else result.files.get("train.jsonl", str(out_dir)))


def _summary(result, mix, elapsed: float, executor: str, workers: int) -> dict:
    from .output import counts

    return {
        "mix": mix.name, "seed": mix.seed, "out": str(result.out), "rows": len(result.rows),
        "train": sum(r["split"] == "train" for r in result.rows),
        "held_out": sum(r["split"] == "held_out" for r in result.rows),
        "rejected": len(result.rejected), "resumed_records": result.resumed, "redrawn_duplicates": result.rerolled,
        "time_s": round(elapsed, 2), "executor": executor, "workers": workers,
        "counts": counts(result.rows), "files": result.files,
    }


def _stderr():
    from rich.console import Console

    return Console(stderr=True)


def _print_summary(console, summary: dict) -> None:
    from rich.table import Table

    console.print(f"{summary['mix']}: {summary['rows']} problems ({summary['train']} train, {summary['held_out']} "
                  f"held out) in {summary['time_s']:.1f} s on {summary['workers']} {summary['executor']} worker(s)"
                  + (f", {summary['redrawn_duplicates']} duplicate draws replaced" if summary["redrawn_duplicates"] else "")
                  + (f", {summary['rejected']} rejected by the CoT writer" if summary["rejected"] else ""))
    labels = [b.label for b in PAPER_BUCKETS]
    table = Table()
    for column in ["suite", *labels, "train", "held out", "optimal", "planner", "total"]:
        table.add_column(column, justify="right")
    keys = [*labels, "train", "held_out", "optimal", "planner", "total"]
    totals = {k: 0 for k in keys}
    for name, c in summary["counts"].items():
        table.add_row(name, *(str(c[k]) for k in keys))
        for k in keys:
            totals[k] += c[k]
    if len(summary["counts"]) > 1:
        table.add_row("all", *(str(totals[k]) for k in keys), style="bold")
    console.print(table)

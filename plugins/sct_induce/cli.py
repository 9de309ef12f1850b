"""``sct domain induce``: the induction loop from the command line.

Exit codes: 0 the domain passed every check, 1 the loop gave up at its repair bound,
2 bad input (unreadable files, no description and no demonstrations, unknown model).
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from sct_sdk.configs import name_values
from sct_sdk.errors import SctError
from sct_sdk.files import read_text

from .checks import CheckOptions
from .demos import load_input
from .loop import InductionOptions, InductionResult, induce


@click.group("domain")
def domain_group() -> None:
    """Planning domains: induce one with a language model."""


@domain_group.command("induce")
@click.option("--from-text", "text_file", type=click.Path(dir_okay=False), help="Task description (text file).")
@click.option("--from-demos", "demos_file", type=click.Path(dir_okay=False),
              help="Demonstrations and test problems (JSON; see docs/induction.md).")
@click.option("--model", "model_spec", required=True, help="Registered model name or model string.")
@click.option("--out", "out_dir", type=click.Path(file_okay=False), help="Write domain.pddl and report.json here.")
@click.option("--max-repairs", default=5, show_default=True, type=click.IntRange(min=0),
              help="Feedback repairs before giving up.")
@click.option("--planner", default="gbfs", show_default=True, help="Planner that solves the test problems.")
@click.option("--timeout", "timeout_s", default=10.0, show_default=True, type=float, help="Seconds per problem.")
@click.option("--sampler", default=None, help="Problem sampler that draws extra test problems of each candidate.")
@click.option("--samples", default=0, show_default=True, type=click.IntRange(min=0), help="Problems to sample.")
@click.option("--sample-option", "sample_options", multiple=True, metavar="KEY=VALUE",
              help="Sampler option, e.g. max_length=8 (VALUE read as JSON when it parses). Repeatable.")
@click.option("--seed", default=0, show_default=True, type=int)
@click.option("--no-prune", is_flag=True, help="Skip hill-climbing pruning.")
@click.option("--max-states", default=2000, show_default=True, type=click.IntRange(min=1),
              help="Reachable states compared per problem when pruning.")
@click.option("--temperature", default=None, type=float, help="Sampling temperature for the model.")
@click.option("--max-tokens", default=None, type=click.IntRange(min=1), help="Reply length limit for the model.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON on stdout.")
def induce_command(text_file, demos_file, model_spec, out_dir, max_repairs, planner, timeout_s, sampler, samples,
                   sample_options, seed, no_prune, max_states, temperature, max_tokens, as_json) -> None:
    """Induce a PDDL domain from a description and/or demonstrations, with repair and pruning."""
    from sct_sdk import default_sct

    if not text_file and not demos_file:
        raise SctError("give --from-text FILE and/or --from-demos FILE")
    source = load_input(read_text(text_file, errors="replace") if text_file else "",
                        read_text(demos_file, errors="replace") if demos_file else None, demos_file or "<demos>")
    sct = default_sct()
    model = sct.model(model_spec)
    chat = {k: v for k, v in (("temperature", temperature), ("max_tokens", max_tokens)) if v is not None}
    options = InductionOptions(
        max_repairs=max_repairs, prune=not no_prune, max_states=max_states, chat=chat,
        check=CheckOptions(planner=planner, timeout_s=timeout_s, sampler=sampler, samples=samples, seed=seed,
                           sampler_options=name_values(sample_options, "--sample-option")))
    sct.planners.get(planner)  # an unknown planner is bad input, before any model call
    if sampler:
        sct.problem_samplers.get(sampler)
    result = induce(sct, model, source, options)
    _write_outputs(result, out_dir)
    if as_json:
        click.echo(json.dumps(result.to_dict(), indent=2))
    elif result.success and not out_dir:
        click.echo(result.domain_text)
    _summary(result)
    raise SystemExit(0 if result.success else 1)


def _write_outputs(result: InductionResult, out_dir: str | None) -> None:
    if not out_dir:
        return
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps(result.to_dict(), indent=2) + "\n", encoding="utf-8")
    domain = out / "domain.pddl"
    if result.success:
        domain.write_text(result.domain_text, encoding="utf-8")
    elif domain.exists():
        domain.unlink()  # a stale domain from an earlier run must not look like this run's result


def _summary(result: InductionResult) -> None:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=f"sct domain induce ({result.status})")
    for column in ("iteration", "prompt", "errors", "first error"):
        table.add_column(column)
    for it in result.iterations:
        first = f"[{it.errors[0].kind}] {it.errors[0].message.splitlines()[0]}" if it.errors else "-"
        table.add_row(str(it.index), it.prompt_kind, str(len(it.errors)), escape(first[:160]))
    console = Console(stderr=True)
    console.print(table)
    if result.pruning is not None:
        log = result.pruning
        console.print(log.skipped or f"pruning: {len(log.removals)} removed, {len(log.rejected)} rejected, "
                                     f"{log.passes} pass(es)")
    click.echo(("" if result.success else "error: ") + result.message, err=True)

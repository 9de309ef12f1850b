"""``sct eval``: data on stdout (the summary path, or JSON with ``--json``), tables on stderr."""

from __future__ import annotations

import json

import click

from sct_tools import AgentLimits

from .methods import METHODS
from .runner import DEFAULT_MAX_TOKENS


@click.command("eval")
@click.option("--model", "models", multiple=True, required=True,
              help="Model string (litellm, e.g. openai/gpt-4o), a local model folder, or a registered name. Repeat to compare.")
@click.option("--suite", "suites", multiple=True, required=True,
              help="Suite name (built on the fly), a folder written by 'sct suite build', or 'paper'. Repeatable.")
@click.option("--method", "methods", multiple=True, type=click.Choice(METHODS), default=("direct",), show_default=True,
              help="Inference method. Repeatable.")
@click.option("--k", type=click.IntRange(min=1), default=5, show_default=True, help="Samples per task for majority-vote.")
@click.option("--n", type=click.IntRange(min=1), default=None, help="Tasks per suite [default: the suite's size].")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of suites built on the fly.")
@click.option("--max-tokens", type=click.IntRange(min=1), default=DEFAULT_MAX_TOKENS, show_default=True,
              help="Generation limit per sample (the paper's: 16384); for tool-critique, of the whole conversation.")
@click.option("--max-tool-calls", type=click.IntRange(min=0), default=AgentLimits.max_tool_calls, show_default=True,
              help="tool-critique: tool calls per task; then the tools are withdrawn for the final answer.")
@click.option("--max-rounds", type=click.IntRange(min=1), default=AgentLimits.max_rounds, show_default=True,
              help="tool-critique: model requests per task.")
@click.option("--temperature", type=click.FloatRange(min=0), default=None,
              help="Sampling temperature [default: 0 for direct and prompt-cot, 0.7 for majority-vote].")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True), default=600.0, show_default=True,
              help="Seconds per model call; a call past it is scored model-error.")
@click.option("--concurrency", type=click.IntRange(min=1), default=4, show_default=True,
              help="Model calls in flight at once.")
@click.option("--out", type=click.Path(file_okay=False), default="evals", show_default=True,
              help="Output folder; a run there resumes from its results.jsonl.")
@click.option("--retry-errors", is_flag=True, help="Run again the tasks logged as model-error (timeouts, outages).")
@click.option("--no-plot", is_flag=True, help="Do not write the PNG plots.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON on stdout.")
@click.pass_context
def eval_command(ctx, models, suites, methods, k, n, seed, max_tokens, max_tool_calls, max_rounds, temperature, timeout,
                 concurrency, out, retry_errors, no_plot, as_json) -> None:
    """Evaluate models on planning suites: success rate, progress score, token cost, failures.

    Writes OUT/results.jsonl (one record per model, method, suite and task), summary.json,
    summary.csv, success_by_bucket.png and success_vs_tokens.png.  Killed runs resume when
    the same command runs again.  Exit status: 0 done (whatever the models scored),
    2 bad input (unknown model or suite, missing API key, unreachable server, a model the
    server does not serve, --max-tokens beyond a model's context).
    """
    from rich.console import Console

    from sct_sdk import Sct, default_sct
    from sct_sdk.progress import show_progress

    from .methods import Method
    from .runner import EvalOptions, evaluate
    from .table import comparison_table, failure_table

    sct = ctx.obj if isinstance(ctx.obj, Sct) else default_sct()
    console = Console(stderr=True)
    options = EvalOptions(max_tokens=max_tokens, temperature=temperature, timeout=timeout, concurrency=concurrency,
                          max_tool_calls=max_tool_calls, max_rounds=max_rounds)
    with show_progress(sct, console):
        result = evaluate(sct, list(models), list(suites), [Method.of(m, k) for m in methods], out, n=n, seed=seed,
                          options=options, plots=not no_plot, retry_errors=retry_errors)
    resumed = len(result.records) - result.ran
    console.print(f"{len(result.records)} records in {result.out}" + (f" ({resumed} resumed)" if resumed else ""),
                  soft_wrap=True, markup=False, highlight=False)
    for spec, style in result.summary["prompt_styles"].items():
        if style["recorded"] is False:
            console.print(f"{spec}: the model directory records no prompt style; it was asked with the paper's prompt",
                          style="yellow", markup=False, highlight=False)
    console.print(comparison_table(result.summary))
    console.print(failure_table(result.summary))
    for run in result.summary["runs"]:
        for message in run["model_errors"]:
            console.print(f"{run['label']}: model call failed: {message}", style="yellow", soft_wrap=True,
                          markup=False, highlight=False)
    if as_json:
        click.echo(json.dumps({"files": {k: str(v) for k, v in result.files.items()}, **result.summary}, indent=2))
    else:
        click.echo(str(result.files["summary_json"]))

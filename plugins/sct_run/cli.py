"""``sct run [--config FILE]``: the main job, with progress on stderr and the report path on stdout."""

from __future__ import annotations

import json

import click

DEFAULT_OUT = "runs/main"


@click.command("run")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
              help="TOML or JSON run config [default: the embedded CPU default; see --show-default].")
@click.option("--recipe", default=None, help="Recipe to run instead of the config's (sct recipe list).")
@click.option("--out", type=click.Path(file_okay=False), default=DEFAULT_OUT, show_default=True,
              help="Output folder; a run there resumes where it stopped.")
@click.option("--set", "overrides", multiple=True, metavar="FIELD=VALUE",
              help="Override a config field, e.g. data.n=200 or sft.epochs=1 (TOML value syntax). Repeatable.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON on stdout.")
@click.option("--show-default", is_flag=True, help="Print the embedded default config (TOML) and exit.")
def run_command(config_file, recipe, out, overrides, as_json, show_default) -> None:
    """Run a recipe end to end: domain, training data, SFT / RL / DPO, evaluation, report.

    The default is the SCT recipe (SFT then CPO) on built-in Blocksworld with a small model
    built from scratch, sized for 2 CPU cores.  Writes OUT/report.md, report.json,
    results.png and training.png, and prints the markdown report's path.  Every stage is
    checkpointed: run the same command again to resume.  Exit status 2: a config error
    (naming the field), an unknown recipe, or another config in OUT.
    """
    from rich.console import Console

    from sct_sdk import default_sct
    from sct_sdk.errors import ConfigError, SctError
    from sct_sdk.progress import show_progress
    from sct_train import parse_overrides

    from .config import default_text, load_run_config
    from .pipeline import Pipeline

    if show_default:
        click.echo(default_text(), nl=False)
        return
    extra = parse_overrides(overrides)
    if recipe:
        extra["recipe"] = recipe
    config = load_run_config(config_file, extra)
    sct = default_sct()
    try:
        pipeline = Pipeline(sct, config, out)
    except ConfigError as exc:  # the checks of the config against the plugins: trainer tables, arms, ...
        if config_file is None:
            raise
        raise SctError(f"{config_file}: {exc}") from None
    console = Console(stderr=True)
    with show_progress(sct, console, info=True):
        report = pipeline.run()
    for run in report["results"]:
        o = run["overall"]
        console.print(f"{run['label']}: success rate {o['success_rate']:.2f}, progress score {o['progress_score']:.2f}",
                      markup=False, highlight=False)
    if as_json:
        click.echo(json.dumps(report, indent=2, default=str))
    else:
        click.echo(report["files"]["markdown"])

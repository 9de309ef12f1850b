"""``sct run [--config FILE]``: the main job, with progress on stderr and the report path on stdout."""

from __future__ import annotations

import json
from typing import Callable

import click

from sct_sdk.progress_lines import ProgressLines

DEFAULT_OUT = "runs/main"


@click.command("run")
@click.option("--config", "config_file", type=click.Path(dir_okay=False), default=None,
              help="TOML or JSON run config [default: the embedded CPU default; see configs/run-default.toml].")
@click.option("--recipe", default=None, help="Recipe to run instead of the config's (sct recipe list).")
@click.option("--out", type=click.Path(file_okay=False), default=DEFAULT_OUT, show_default=True,
              help="Output folder; a run there resumes where it stopped.")
@click.option("--set", "overrides", multiple=True, metavar="FIELD=VALUE",
              help="Override a config field, e.g. data.n=200 or sft.epochs=1 (TOML value syntax). Repeatable.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON on stdout.")
def run_command(config_file, recipe, out, overrides, as_json) -> None:
    """Run a recipe end to end: domain, training data, SFT / RL / DPO, evaluation, report.

    The default is the SCT recipe (SFT then CPO) on built-in Blocksworld with a small model
    built from scratch, sized for 2 CPU cores.  Writes OUT/report.md, report.json,
    results.png and training.png, and prints the markdown report's path.  Every stage is
    checkpointed: run the same command again to resume.  Exit status 2: a config error
    (naming the field), an unknown recipe, or another config in OUT.
    """
    from rich.console import Console

    from sct_sdk import default_sct
    from sct_train.cli import parse_overrides

    from .config import load_run_config
    from .pipeline import Pipeline

    extra = parse_overrides(overrides)
    if recipe:
        extra["recipe"] = recipe
    config = load_run_config(config_file, extra)
    console = Console(stderr=True)
    with ProgressLines(console, info=True) as lines:
        report = Pipeline(default_sct(), config, out, status=_stage_status(lines), progress=lines.update).run()
    for run in report["results"]:
        o = run["overall"]
        console.print(f"{run['label']}: success rate {o['success_rate']:.2f}, progress score {o['progress_score']:.2f}",
                      markup=False, highlight=False)
    if as_json:
        click.echo(json.dumps(report, indent=2, default=str))
    else:
        click.echo(report["files"]["markdown"])


def _stage_status(lines: ProgressLines) -> Callable[[str, str], None]:
    """The pipeline's ``status`` callback: a stage "running" starts its progress, any other
    message ends it with a ``stage: message`` line."""

    def status(stage: str, message: str) -> None:
        if message == "running":
            lines.start(stage, unit="step" if stage.startswith("train:") else "")
        else:
            lines.finish(stage, message)

    return status

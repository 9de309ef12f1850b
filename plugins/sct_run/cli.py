"""``sct run [--config FILE]``: the main job, with rich progress on stderr and the report path on stdout."""

from __future__ import annotations

import json

import click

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
    with _StageBars(console) as bars:
        report = Pipeline(default_sct(), config, out, status=bars.status, progress=bars.progress).run()
    for run in report["results"]:
        o = run["overall"]
        console.print(f"{run['label']}: success rate {o['success_rate']:.2f}, progress score {o['progress_score']:.2f}",
                      markup=False, highlight=False)
    if as_json:
        click.echo(json.dumps(report, indent=2, default=str))
    else:
        click.echo(report["files"]["markdown"])


class _StageBars:
    """A line per finished stage and a progress bar for the running one, on stderr."""

    def __init__(self, console):
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        self.console = console
        self.bars = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                             TextColumn("{task.fields[info]}"), TimeElapsedColumn(), console=console, transient=True)
        self.tasks: dict[str, int] = {}

    def __enter__(self) -> "_StageBars":
        self.bars.start()
        return self

    def __exit__(self, *exc) -> None:
        self.bars.stop()

    def status(self, stage: str, message: str) -> None:
        if message == "running":
            self.tasks[stage] = self.bars.add_task(stage, total=None, info="")
            return
        if stage in self.tasks:
            self.bars.remove_task(self.tasks.pop(stage))
        self.console.print(f"{stage}: {message}", markup=False, highlight=False)

    def progress(self, stage: str, done: int, total: int, info: str) -> None:
        if stage in self.tasks:
            self.bars.update(self.tasks[stage], completed=done, total=total or None, info=info)

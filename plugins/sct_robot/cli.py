"""``sct robot``: execute a plan on a robot backend, perceive a scene, run the robot experiment.

Bad input (no skill for a step, an unknown object, an unreachable or out-of-workspace target)
exits 2 with one line naming the step, before anything moves; an execution that stops (a
perceived mismatch, a lost connection) exits 1 naming the step."""

from __future__ import annotations

import json
from pathlib import Path

import click


from .experiment import PERCEPTIONS, SCENES, run_experiment, success_table


@click.group("robot")
def robot_group() -> None:
    """Robots: execute plans (PyBullet, UR5e, VLA), perceive scenes, the robot experiment."""


@robot_group.command("execute")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False))
@click.argument("plan", type=click.Path(dir_okay=False))
@click.option("--backend", default="pybullet", show_default=True, help="A robot backend: pybullet, ur5e, vla, ...")
@click.option("--scene", type=click.Path(dir_okay=False), help="A scene file (default: the domain's built-in one).")
@click.option("--record", type=click.Path(file_okay=False), help="Write the camera's frames and a video here.")
@click.option("--dry-run", is_flag=True, help="Check the plan and print every motion; move nothing.")
@click.option("--no-perceive", is_flag=True, help="Do not perceive the state after each step.")
@click.option("--option", "options", multiple=True, metavar="NAME=VALUE",
              help="A backend option (JSON value, or a string), e.g. --option host=192.168.1.10.")
@click.option("--json", "as_json", is_flag=True, help="Print the report as JSON.")
def execute_command(domain, problem, plan, backend, scene, record, dry_run, no_perceive, options, as_json) -> None:
    """Execute PLAN (a plan file) for DOMAIN and PROBLEM on a robot backend."""
    from sct_sdk import default_sct
    from sct_sdk.files import read_text

    sct = default_sct()
    task = sct.load_task(domain, problem)
    steps = sct.parse_plan(read_text(plan), task)
    chosen = sct.robot_backends.get(backend)
    from sct_sdk.configs import name_values

    kwargs = {**name_values(options, "--option"), "scene": scene, "dry_run": dry_run, "perceive": not no_perceive}
    if record:
        kwargs["record"] = record
    report = chosen.execute(task, steps, **kwargs)
    if as_json:
        click.echo(json.dumps(report.to_dict(), indent=2))
    else:
        for line in report.data.get("motions", []) if dry_run else []:
            click.echo(line)
        click.echo(f"{'ok' if report.ok else 'stopped'}: {report.completed}/{report.total} steps"
                   + (f" - {report.message}" if report.message else ""))
    if not report.ok:
        raise SystemExit(1)


@robot_group.command("perceive")
@click.argument("domain", type=click.Path(dir_okay=False))
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--backend", default="rule", show_default=True, help="A perception backend: rule, vlm, ...")
@click.option("--scene", type=click.Path(dir_okay=False), help="A scene file (rule; default: the built-in one).")
@click.option("--noise", help="Perception noise, e.g. drop=0.1,add=0.05,swap=0.05,seed=3.")
@click.option("--trial", type=int, default=0, show_default=True, help="The trial the noise is drawn for.")
@click.option("--model", help="vlm: the vision model (a litellm model string or a registered model).")
@click.option("--image", type=click.Path(dir_okay=False), help="vlm: the scene's image (PNG or JPEG).")
def perceive_command(domain, problem, backend, scene, noise, trial, model, image) -> None:
    """Print the state a perception backend reads for DOMAIN and PROBLEM, an atom a line, and
    (on stderr) how it differs from the problem's initial state."""
    from sct_sdk import default_sct

    from .noise import PerceptionNoise

    sct = default_sct()
    task = sct.load_task(domain, problem)
    options: dict = {"trial": trial}
    if noise:
        options["noise"] = PerceptionNoise.parse(noise)
    if backend == "rule":
        options["scene"] = scene
    if model:
        options["model"] = model
    if image:
        options["image"] = image
    state = sct.perception_backends.get(backend).perceive(task, **options)
    for atom in sorted(state):
        click.echo(str(atom))
    missing, extra = sorted(task.problem.init - state), sorted(state - task.problem.init)
    click.echo(f"{len(state)} atoms; against the problem's initial state: {len(missing)} missing"
               + (f" ({' '.join(map(str, missing[:5]))}{' ...' if len(missing) > 5 else ''})" if missing else "")
               + f", {len(extra)} extra"
               + (f" ({' '.join(map(str, extra[:5]))}{' ...' if len(extra) > 5 else ''})" if extra else ""), err=True)


@robot_group.command("experiment")
@click.option("--trials", type=int, default=20, show_default=True, help="Trials per cell.")
@click.option("--scenes", default=",".join(SCENES), show_default=True, help="Comma-separated: room, lab.")
@click.option("--planner", "planners", multiple=True, help="gbfs (default) or a model spec; repeat for several.")
@click.option("--perception", "perceptions", multiple=True,
              help=f"rule, noise:P or vlm:MODEL; repeat (default: {', '.join(PERCEPTIONS)}).")
@click.option("--executor", default="pybullet", show_default=True, help="The robot backend that executes.")
@click.option("--replan", type=int, default=0, show_default=True,
              help="Perceive and plan again after a mismatch, up to this many times.")
@click.option("--out", type=click.Path(file_okay=False), default="runs/robot", show_default=True,
              help="Where results.jsonl goes (an existing one is resumed).")
def experiment_command(trials, scenes, planners, perceptions, executor, replan, out) -> None:
    """The paper's robot experiment: planner x perception on the Room and Lab scenes."""
    from sct_sdk import default_sct

    records = run_experiment(default_sct(), out, trials=trials, scenes=[s.strip() for s in scenes.split(",") if s.strip()],
                             planners=planners or ("gbfs",), perceptions=perceptions or PERCEPTIONS,
                             executor=executor, replan=replan)
    print_table(records)
    click.echo(f"{len(records)} trials in {Path(out) / 'results.jsonl'}", err=True)


def print_table(records: list[dict]) -> None:
    """The paper's table: a row per perception, a column per planner and scene, success rates."""
    from rich.console import Console
    from rich.table import Table

    table = success_table(records)
    columns = list(dict.fromkeys(key for row in table.values() for key in row))  # in the order run
    out = Table(title="Robot experiment: success rate (successes/trials)")
    out.add_column("logical states estimation")
    for planner, scene in columns:
        out.add_column(f"{planner}\n{scene}", justify="right")
    for perception, row in table.items():
        cells = []
        for key in columns:
            won, total = row.get(key, (0, 0))
            cells.append(f"{won / total:.2f} ({won}/{total})" if total else "-")
        out.add_row(perception, *cells)
    Console().print(out)

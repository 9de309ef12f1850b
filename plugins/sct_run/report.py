"""The run's report: ``report.md`` (tables laid out like the paper's), ``report.json``, two PNGs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sct_sdk.files import write_text_atomic
from sct_sdk.recipes import Recipe

from .results import BaseModel, DataResult, DomainResult, EvalResult, Model, TrainedModel

#: training-log keys plotted and tabulated, per stage kind (another kind: its loss)
CURVES = {"sft": ("loss",), "dpo": ("loss", "rewards/margins"),
          "rl": ("reward", "rewards/goal_fraction_reward/mean", "rewards/constraint_cost/mean", "cpo/multiplier", "kl")}
DEFAULT_CURVES = ("loss",)


def write_report(out: Path, config: dict[str, Any], recipe: Recipe, domain: DomainResult, data: DataResult,
                 models: list[Model], evaluation: EvalResult, arms: list[dict] | None = None,
                 datasets: list[DataResult] | None = None) -> dict[str, Any]:
    """Write the report files into ``out``; returns ``report.json``'s content.  ``config``: the
    run config's mapping; ``models``: the base model, then the trained ones; ``arms``: the
    ``[[arms]]`` of a comparison (label, recipe, cot, stages and the label of its final model);
    ``datasets``: every training set built (one per CoT writer)."""
    labels = {m.model: m.label for m in models}
    runs = [{**run, "label": labels.get(run["model"], run["label"])} for run in evaluation.summary["runs"]]
    report = {
        "recipe": {"name": recipe.name, "description": recipe.description, "cot": recipe.cot, "stages": [s.label for s in recipe.stages],
                   "method": recipe.method},
        "config": config,
        "domain": domain.to_json(),
        "data": data.to_json(),
        "models": [{k: v for k, v in m.to_json().items() if k != "log"} for m in models],
        "suites": evaluation.summary["suites"],
        "results": runs,
        "arms": arms or [],
        "datasets": [d.to_json() for d in datasets or [data]],
        "files": {"markdown": str(out / "report.md"), "json": str(out / "report.json"),
                  "results_png": str(out / "results.png"), "training_png": str(out / "training.png"),
                  "eval": evaluation.folder},
    }
    from .plots import plot_results, plot_training

    plot_results(runs, report["suites"], out / "results.png")
    plot_training(models[1:], out / "training.png")
    write_text_atomic(out / "report.json", json.dumps(report, indent=2, default=str) + "\n")
    write_text_atomic(out / "report.md", markdown(report, models))
    return report


def markdown(report: dict[str, Any], models: list[Model]) -> str:
    """The report as markdown: setup, results (success rate / progress score / tokens), training."""
    recipe, data, domain, arms = report["recipe"], report["data"], report["domain"], report["arms"]
    lines = [f"# sct run: {recipe['name']}", "", recipe["description"], "",
             f"- domain: `{domain['name']}` ({domain['source']})"]
    if arms:
        lines += [f"- training data: {data['train']} problems, {data['held_out']} held out, the same for every arm; "
                  "CoT " + ", ".join(f"`{d['cot']}` (`{d['folder']}`)" for d in report["datasets"])]
    else:
        lines += [f"- training data: {data['train']} problems, {data['held_out']} held out, CoT `{data['cot']}`"
                  + (f" (the recipe's is `{recipe['cot']}`; set `data.cot` to use it)"
                     if recipe["cot"] and recipe["cot"] != data["cot"] else "") + f" (`{data['folder']}`)"]
    lines += [f"- base model: {_base_line(models[0])}; prompt style `{data.get('prompt_style', 'paper')}` "
              "(in training and evaluation; recorded in every model directory)",
              (f"- {len(arms)} arms (below)" if arms else
               f"- stages: {' -> '.join(recipe['stages']) or 'none (inference baseline)'}")
              + f"; evaluated with `{recipe['method']}`", ""]
    suites = report["suites"]
    if arms:
        lines += arms_table(arms, report["results"], suites)
    lines += ["## Results", "",
              "Success rate / progress score per suite and overall (mean completion tokens overall), "
              "as in the paper's Table 1.", ""]
    header = ["model", *suites, "overall", "tokens", "tokens / solved"]
    lines += ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for run in report["results"]:
        cells = [_cell(run["suites"].get(s)) for s in suites] + [_cell(run["overall"])]
        tokens = run["overall"].get("mean_completion_tokens")
        lines.append(f"| {run['label']} | " + " | ".join(cells) + f" | {'-' if tokens is None else f'{tokens:.0f}'} | "
                     f"{_tokens_per_solved(run['overall'])} |")
    lines += ["", "Failures of the first invalid step, overall:", ""]
    categories = [c for c in next(iter(report["results"]), {}).get("overall", {}).get("failures", {})]
    lines += ["| model | " + " | ".join(categories) + " |", "|---|" + "---|" * len(categories)]
    for run in report["results"]:
        lines.append(f"| {run['label']} | " + " | ".join(str(run["overall"]["failures"][c]) for c in categories) + " |")
    lines += ["", "## What each stage added", ""] + stage_gains(report["results"], suites, models)
    lines += ["", "## Training", "", "| stage | steps | seconds | tokens/s | " + " | ".join(_all_curve_keys()) + " |",
              "|---|---|---|---|" + "---|" * len(_all_curve_keys())]
    trained = [m for m in models if isinstance(m, TrainedModel)]
    for m in trained:
        t = m.throughput
        last = _last_values(m.log)
        values = [f"{last[k]:.4g}" if k in last else "-" for k in _all_curve_keys()]
        rate = t.get("tokens_per_second")
        lines.append(f"| {m.label} | {m.global_step} | {t['seconds']:.0f} | {'-' if rate is None else f'{rate:.0f}'} | "
                     + " | ".join(values) + " |")
    lines += [""] + [line for m in trained if (line := constraint_line(m.label, m.log))]
    lines += ["", "Last logged value of each quantity; curves in `training.png`, every step in each stage's "
              "`train.json` (RL: `dual.jsonl` holds the multiplier per step).", "",
              "![results](results.png)", "", "![training](training.png)", ""]
    return "\n".join(lines)


def _base_line(base: BaseModel) -> str:
    if not base.built:
        return f"`{base.model}`"
    return f"built here ({base.parameters:,} parameters, {base.tokenizer or 'bpe'} tokenizer)"


def arms_table(arms: list[dict], results: list[dict], suites: list[str]) -> list[str]:
    """The comparison: one row per arm (recipe, CoT, stages) with its final model's results."""
    by_label = {run["label"]: run for run in results}
    header = ["arm", "recipe", "CoT", "stages", *suites, "overall", "tokens / solved"]
    lines = ["## Arms", "", "Success rate / progress score of each arm's final model; tokens per solved task "
             "(all completion tokens over the tasks solved), overall.", "",
             "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for arm in arms:
        run = by_label[arm["model"]]  # every arm trains, and every trained model is evaluated
        cells = [_cell(run["suites"].get(s)) for s in suites] + [_cell(run["overall"]), _tokens_per_solved(run["overall"])]
        lines.append(f"| {arm['label']} | {arm['recipe']} | `{arm['cot']}` | {' -> '.join(arm['stages']) or '-'} | "
                     + " | ".join(cells) + " |")
    return lines + [""]


def stage_gains(results: list[dict], suites: list[str], models: list[Model] = ()) -> list[str]:
    """One line per training stage: its change in success rate and progress score against the
    model it started from (a trained model's ``from_``, else the label before the last ``+``),
    overall and per suite; a stage that improved nothing says so."""
    lines = []
    by_label = {run["label"]: run for run in results}
    starts = {m.label: m.from_ for m in models if isinstance(m, TrainedModel)}
    for run in results:
        start = starts.get(run["label"]) or run["label"].rpartition("+")[0]
        previous = by_label.get(start)
        if previous is None:
            if start:
                o = run["overall"]
                lines.append(f"- `{run['label']}`: overall success {o['success_rate']:.2f}, progress "
                             f"{o['progress_score']:.2f}; `{start}` was not evaluated (`eval.base = false`: "
                             "a model built from scratch solves nothing before training)")
            continue
        parts = [f"{name} {_delta(run, previous, name)}" for name in suites if name in run["suites"]]
        success = run["overall"]["success_rate"] - previous["overall"]["success_rate"]
        progress = run["overall"]["progress_score"] - previous["overall"]["progress_score"]
        verdict = "" if success > 0 or progress > 0 else " — no improvement on the model it started from"
        lines.append(f"- `{run['label']}` against `{previous['label']}`: overall success {success:+.2f}, "
                     f"progress {progress:+.2f} ({'; '.join(parts)}){verdict}")
    return lines or ["- no training stage"]


def constraint_line(label: str, log: list[dict]) -> str:
    """For a CPO stage (its ``label`` and training ``log``): the constraint cost early and late
    in training against its limit d, and where the multiplier went; empty for other stages."""
    steps = [e for e in log if isinstance(e.get("cpo/cost"), (int, float))]
    if not steps:
        return ""
    tenth = max(1, len(steps) // 10)
    early = sum(e["cpo/cost"] for e in steps[:tenth]) / tenth
    late = sum(e["cpo/cost"] for e in steps[-tenth:]) / tenth
    multipliers = [e["cpo/multiplier"] for e in steps]
    limit = steps[-1]["cpo/cost_limit"]
    trend = "fell" if late < early else "did not fall"
    where = "within" if late <= limit else "above"
    return (f"- `{label}` constraint: mean cost C per completion {early:.2f} over the first "
            f"{tenth} logged steps, {late:.2f} over the last {tenth} ({trend}; {where} the limit d = {limit:g}); "
            f"multiplier {multipliers[0]:.2f} -> {multipliers[-1]:.2f} (highest {max(multipliers):.2f})")


def _delta(run: dict, previous: dict, suite: str) -> str:
    now, before = run["suites"][suite], previous["suites"].get(suite)
    if not before:
        return "-"
    return (f"{now['success_rate'] - before['success_rate']:+.2f} / "
            f"{now['progress_score'] - before['progress_score']:+.2f}")


def _tokens_per_solved(stats: dict) -> str:
    tokens, solved = stats.get("mean_completion_tokens"), stats.get("successes")
    if tokens is None or not solved:
        return "-"
    return f"{tokens * stats['n'] / solved:.0f}"


def _cell(stats: dict | None) -> str:
    if not stats:
        return "-"
    return f"{stats['success_rate']:.2f} / {stats['progress_score']:.2f}"


def _all_curve_keys() -> list[str]:
    return list(dict.fromkeys(k for keys in CURVES.values() for k in keys))


def _last_values(log: list[dict]) -> dict[str, float]:
    out: dict[str, float] = {}
    for entry in log:
        for key, value in entry.items():
            if isinstance(value, (int, float)) and key != "step":
                out[key] = value
    return out

"""The main job: domain -> training data -> base model -> the recipe's stages -> evaluation -> report.

Every stage writes under the output folder and is recorded in ``stages.jsonl`` (a
``ResultLog``) when it is done; the long ones resume inside themselves (the data build from
its log, trainers from their checkpoints, the evaluation from ``results.jsonl``), so a run
killed at any point and started again continues where it stopped.  ``run.json`` keeps the
config: another config in the same folder is refused.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable

from sct_sdk import Sct
from sct_sdk.configs import to_mapping
from sct_sdk.errors import ConfigError, SctError
from sct_sdk.files import write_json_atomic
from sct_sdk.recipes import Recipe, Stage
from sct_sdk.resultlog import ResultLog

from .config import RunConfig

#: ``status(stage, message)`` when a stage starts or ends; ``progress(stage, done, total, info)``
Status = Callable[[str, str], None]
Progress = Callable[[str, int, int, str], None]


@dataclass(frozen=True)
class Arm:
    """A model to train: its ``[[arms]]`` label (``None``: the run's recipe alone), the recipe
    it follows, the CoT writer of its data and its stages."""

    label: str | None
    recipe: Recipe
    cot: str
    stages: tuple[Stage, ...]


class Pipeline:
    """One run of ``config`` into ``out``."""

    def __init__(self, sct: Sct, config: RunConfig, out: str | Path, status: Status | None = None,
                 progress: Progress | None = None):
        self.sct, self.config, self.out = sct, config, Path(out)
        self.recipe: Recipe = sct.recipes.get(config.recipe)
        self.arms = self._arms()
        self.status = status or (lambda stage, message: None)
        self.progress = progress or (lambda stage, done, total, info: None)
        self._check_config()
        self.out.mkdir(parents=True, exist_ok=True)
        self._claim_folder()
        self.stages = ResultLog(self.out / "stages.jsonl")

    # --- arms and checks -----------------------------------------------------------------------
    def _arms(self) -> tuple[Arm, ...]:
        """The models to train: the recipe's one, or one per ``[[arms]]`` entry."""
        data_cot = self.config.data.cot
        if not self.config.arms:
            return (Arm(None, self.recipe, data_cot or self.recipe.cot or "none", self.recipe.stages),)
        arms = []
        for index, cfg in enumerate(self.config.arms):
            recipe = self.sct.recipes.get(cfg.recipe)
            try:
                stages = recipe.stages if cfg.stages is None else tuple(Stage.of(label) for label in cfg.stages)
            except SctError as exc:
                raise ConfigError(f"arms[{index}].stages", str(exc)) from None
            if not stages:
                raise ConfigError(f"arms[{index}].stages", f"arm '{cfg.label}' trains nothing: give it a stage")
            if recipe.method != self.recipe.method:
                raise ConfigError(f"arms[{index}].recipe", f"'{recipe.name}' is evaluated with '{recipe.method}'; "
                                                           f"the run evaluates every arm with '{self.recipe.method}'")
            arms.append(Arm(cfg.label, recipe, cfg.cot or data_cot or recipe.cot or "none", stages))
        return tuple(arms)

    def _check_config(self) -> None:
        authors: dict[str, str | None] = {}
        for arm in self.arms:
            recipe, config = arm.recipe, self.config
            if recipe.cot_author == "teacher" and not config.teacher:
                raise ConfigError("teacher", f"recipe '{recipe.name}' distils CoT from a teacher: set teacher = MODEL")
            if recipe.cot_author == "base" and not config.base_model.path:
                raise ConfigError("base_model.path", f"recipe '{recipe.name}' has the base model write its own CoT: "
                                                     "a model built from scratch cannot; set base_model.path")
            author = self.cot_author(arm)
            if arm.cot == "llm" and author is None:
                raise ConfigError("teacher", "data.cot = 'llm' needs a model to write the CoT: set teacher = MODEL")
            if authors.setdefault(arm.cot, author) != author:
                raise ConfigError("arms", f"arms with CoT '{arm.cot}' have it written by different models; "
                                          "one run builds one dataset per CoT writer")

    def cot_author(self, arm: Arm) -> str | None:
        """The model that writes an arm's ``llm`` CoT: the base model (Self-Distill) or the teacher."""
        if arm.cot != "llm":
            return None
        return self.config.base_model.path if arm.recipe.cot_author == "base" else self.config.teacher

    @property
    def prompt_style(self) -> str:
        """How tasks are put to the models: ``base_model.prompt_style``, else ``compact`` for a
        model built here, the style recorded in the base model's directory, or the paper's."""
        from sct_sdk.prompts import DEFAULT_PROMPT_STYLE, recorded_prompt_style

        cfg = self.config.base_model
        if cfg.prompt_style:
            return cfg.prompt_style
        if not cfg.path:
            return "compact"
        return recorded_prompt_style(cfg.path) or DEFAULT_PROMPT_STYLE

    def _claim_folder(self) -> None:
        marker = self.out / "run.json"
        wanted = {"config": to_mapping(self.config)}
        if marker.is_file():
            if json.loads(marker.read_text(encoding="utf-8")) != json.loads(json.dumps(wanted)):
                raise SctError(f"{self.out} holds a run with another config; choose another --out or the same config")
        else:
            write_json_atomic(marker, wanted)

    # --- the stages ---------------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        """Run (or resume) every stage; returns the report (also in ``report.json``)."""
        from sct_train.runtime import quiet_libraries

        quiet_libraries()
        domain = self._stage("domain", self._domain)
        cots = list(dict.fromkeys(arm.cot for arm in self.arms))
        single = self.config.arms == ()
        datas = {cot: self._stage("data" if single else f"data:{cot}", lambda: self._data(domain, cot, single))
                 for cot in cots}
        _same_problems(datas)
        base = self._stage("base", lambda: self._base(list(datas.values())))
        trained, finals = self._train_arms(base, datas, single)
        models = [base, *trained]
        evaluation = self._stage("eval", lambda: self._evaluate(models, datas[cots[0]]))
        arms = [] if single else [{"label": arm.label, "recipe": arm.recipe.name, "cot": arm.cot,
                                   "stages": [s.label for s in arm.stages], "model": final["label"]}
                                  for arm, final in zip(self.arms, finals)]
        from .report import write_report

        self.status("report", "writing the report")
        return write_report(self.out, self.config, self.recipe, domain, datas[cots[0]], models, evaluation,
                            arms=arms, datasets=list(datas.values()))

    def _train_arms(self, base: dict[str, Any], datas: dict[str, dict[str, Any]],
                    single: bool) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
        """Every arm's stages from ``base``, each (CoT, leading stages) trained once; returns the
        trained models in order and each arm's final model."""
        trained: dict[tuple[str, tuple[str, ...]], dict[str, Any]] = {}
        finals = []
        for arm in self.arms:
            previous = base
            for index, stage in enumerate(arm.stages, 1):
                chain = tuple(s.label for s in arm.stages[:index])
                if (arm.cot, chain) not in trained:
                    name = f"{index}-{stage.label}" if single else f"{arm.cot}/{'+'.join(chain)}"
                    label = f"{previous['label']}+{stage.label}" if single else f"{arm.cot}: base+{'+'.join(chain)}"
                    trained[arm.cot, chain] = self._stage(
                        f"train:{name}", lambda: self._train(stage, name, label, previous, datas[arm.cot]))
                previous = trained[arm.cot, chain]
            finals.append(previous)
        return list(trained.values()), finals

    def _stage(self, name: str, work: Callable[[], dict[str, Any]]) -> dict[str, Any]:
        if name in self.stages:
            self.status(name, "done before (resumed)")
            return self.stages.records[name]["result"]
        self.status(name, "running")
        result = work()
        self.stages.append({"id": name, "result": result})
        self.status(name, "done")
        return result

    def _domain(self) -> dict[str, Any]:
        folder = self.out / "domain"
        folder.mkdir(exist_ok=True)
        cfg = self.config.domain
        if cfg.induce_model:
            return self._induce(folder)
        from sct_data.domain_mix import domain_text_of

        text = domain_text_of(self.sct, cfg.name)
        domain = self.sct.parse_domain(text, cfg.name)
        (folder / "domain.pddl").write_text(text, encoding="utf-8")
        builtin = not Path(cfg.name).is_file()
        return {"name": domain.name, "source": "built-in" if builtin else "file", "file": str(folder / "domain.pddl"),
                "generator": builtin, "seeds": []}

    def _induce(self, folder: Path) -> dict[str, Any]:
        from sct_induce import InductionOptions, induce, load_input
        from sct_induce.problems import build_problem

        cfg = self.config.domain
        description = _read(cfg.description) if cfg.description else ""
        source = load_input(description, _read(cfg.demos), cfg.demos)
        result = induce(self.sct, self.sct.model(cfg.induce_model), source, InductionOptions(max_repairs=cfg.max_repairs))
        write_json_atomic(folder / "induction.json", result.to_dict())
        if not result.success:
            raise SctError(f"domain induction with {cfg.induce_model}: {result.message}")
        (folder / "domain.pddl").write_text(result.domain_text, encoding="utf-8")
        actions = tuple(step for demo in source.demonstrations for step in demo.actions)
        seeds = []
        for index, spec in enumerate(source.test_problems()):
            problem = build_problem(result.domain, spec, actions)
            path = folder / f"seed-{index:02d}.pddl"
            path.write_text(self.sct.write_problem(problem, result.domain), encoding="utf-8")
            seeds.append(str(path))
        return {"name": result.domain.name, "source": "induced", "file": str(folder / "domain.pddl"),
                "generator": False, "seeds": seeds, "model": cfg.induce_model}

    def _data(self, domain: dict[str, Any], cot: str, single: bool) -> dict[str, Any]:
        from sct_data import BuildConfig, build_dataset
        from sct_data.domain_mix import single_domain_mix

        cfg = self.config.data
        name = self.config.domain.name if domain["generator"] else domain["file"]
        if cfg.mix == "paper":
            from sct_data import PAPER_MIX

            mix = PAPER_MIX if cfg.n == PAPER_MIX.train else PAPER_MIX.scaled(cfg.n)
        else:
            generated = domain["generator"]  # a suite's families draw the problems; else random walks
            mix = single_domain_mix(name, tuple(domain["seeds"]), "auto", cfg.n, cfg.held_out, cfg.buckets,
                                    cfg.min_length, cfg.max_length, cfg.seed, 10, "changed",
                                    suite=cfg.suite if generated else None,
                                    distribution="natural" if generated and cfg.lengths == "natural" else "weighted")
        folder = self.out / "data" if single else self.out / "data" / cot
        arm = next(arm for arm in self.arms if arm.cot == cot)

        def progress(phase: str, done: int, total: int) -> None:
            self.progress("data" if single else f"data:{cot}", done, total, phase)

        config = BuildConfig(mix=mix, cot=cot, model=self.cot_author(arm), suboptimal=cfg.suboptimal,
                             repeats=cfg.repeats, prompt_style=self.prompt_style)
        result = build_dataset(folder, config, workers=cfg.workers, progress=progress)
        splits = [row["split"] for row in result.rows]
        return {"folder": str(folder), "cot": cot, "prompt_style": self.prompt_style,
                "train": splits.count("train"), "held_out": splits.count("held_out")}

    def _base(self, datas: list[dict[str, Any]]) -> dict[str, Any]:
        cfg = self.config.base_model
        if cfg.path:
            return {"label": "base", "model": cfg.path, "built": False}
        from sct_hf.tiny import build_tiny_model
        from sct_train.rows import load_rows

        from sct_sdk.prompts import record_prompt_style

        folder, staging = self.out / "models" / "base", self.out / "models" / "base.tmp"
        shutil.rmtree(staging, ignore_errors=True)
        rows = [row for data in datas for row in load_rows(data["folder"], "train")]
        texts = [m["content"] for row in rows for m in row["messages"]]
        build_tiny_model(staging, texts, tokenizer=cfg.tokenizer, vocab_size=cfg.vocab_size, hidden_size=cfg.hidden_size,
                         num_layers=cfg.num_layers, num_heads=cfg.num_heads,
                         max_position_embeddings=cfg.max_position_embeddings, seed=cfg.seed)
        record_prompt_style(staging, self.prompt_style)
        shutil.rmtree(folder, ignore_errors=True)
        os.replace(staging, folder)
        return {"label": "base", "model": str(folder), "built": True, "parameters": _parameters(folder),
                "tokenizer": cfg.tokenizer}

    def _train(self, stage: Stage, name: str, label: str, previous: dict[str, Any],
               data: dict[str, Any]) -> dict[str, Any]:
        from sct_train.dpo import train_dpo
        from sct_train.rl import train_rl
        from sct_train.runtime import progress_info
        from sct_train.sft import train_sft

        settings = self.config.trainer(stage.kind, previous["model"], data["folder"],
                                       str(self.out / "models" / name))
        if stage.kind == "rl":
            settings = replace(settings, objective=stage.objective)

        def progress(step: int, total: int, logs: dict[str, Any]) -> None:
            self.progress(f"train:{name}", step, total, progress_info(logs))

        if stage.kind == "sft":
            summary = train_sft(settings, progress=progress)
        elif stage.kind == "rl":
            summary = train_rl(settings, self.sct, progress=progress)
        else:
            summary = train_dpo(settings, self.sct, progress=progress)
        return {"label": label, "model": summary["model"], "stage": stage.label, "from": previous["label"],
                "output_dir": settings.output_dir,
                "global_step": summary["global_step"], "train_loss": summary["train_loss"],
                "throughput": summary["throughput"], "log": summary["log"], "dual_log": summary.get("dual_log")}

    def _evaluate(self, models: list[dict[str, Any]], data: dict[str, Any]) -> dict[str, Any]:
        from sct_eval import EvalOptions, Method, evaluate

        cfg = self.config.eval
        evaluated = models if cfg.base or len(models) == 1 else models[1:]
        specs = [m["model"] for m in evaluated] + list(cfg.models)
        method = Method.of(self.recipe.method, cfg.k)

        def progress(label: str, done: int, total: int) -> None:
            self.progress("eval", done, total, label)

        result = evaluate(self.sct, specs, [data["folder"], *cfg.suites], [method], self.out / "eval", n=cfg.n,
                          options=EvalOptions(max_tokens=cfg.max_tokens, concurrency=1), progress=progress,
                          plots=False,  # the report draws its own, with the models' labels
                          names={m["model"]: m["label"] for m in models})
        return {"folder": str(result.out), "summary": result.summary,
                "files": {k: str(v) for k, v in result.files.items()}}


def _same_problems(datas: dict[str, dict[str, Any]]) -> None:
    """Arms compare CoT writers on the same problems: every dataset must hold the same ones."""
    from sct_train.rows import load_rows

    if len(datas) < 2:
        return
    seen = {cot: [(r["id"], r["problem_pddl"]) for split in ("train", "held_out") for r in load_rows(d["folder"], split)]
            for cot, d in datas.items()}
    first, *others = seen
    for cot in others:
        if seen[cot] != seen[first]:
            raise SctError(f"the datasets of CoT '{first}' and '{cot}' hold different problems; "
                           "rebuild them from the same data config")


def _parameters(folder: Path) -> int:
    from safetensors import safe_open

    total = 0
    with safe_open(str(folder / "model.safetensors"), "pt") as f:
        for key in f.keys():
            count = 1
            for n in f.get_slice(key).get_shape():
                count *= n
            total += count
    return total


def _read(path: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise SctError(f"{path}: cannot read file: {exc.strerror}") from None

"""The main job: domain -> training data -> base model -> the recipe's stages -> evaluation -> report.

Each training stage runs the registered trainer of its kind (``sct.trainers``).  Every stage
writes under the output folder and is recorded in ``stages.jsonl`` (a ``ResultLog`` of the
records of ``sct_run.results``) when it is done; the long ones resume inside themselves (the
data build from its log, trainers from their checkpoints, the evaluation from
``results.jsonl``), so a run killed at any point and started again continues where it
stopped.  ``run.json`` keeps the config: another config in the same folder is refused.
"""

from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, TypeVar

from sct_sdk import Sct
from sct_sdk.configs import check_choice
from sct_sdk.errors import ConfigError, SctError
from sct_sdk.files import claim_folder, read_text, write_json_atomic
from sct_sdk.progress import ProgressTask
from sct_sdk.recipes import Recipe, Stage
from sct_sdk.resultlog import ResultLog

from .config import RunConfig, trainer_settings
from .results import BaseModel, DataResult, DomainResult, EvalResult, Model, Record, TrainedModel

R = TypeVar("R", bound=Record)


@dataclass(frozen=True)
class Arm:
    """A model to train: its ``[[arms]]`` label (``None``: the run's recipe alone), the recipe
    it follows, the CoT writer of its data and its stages."""

    label: str | None
    recipe: Recipe
    cot: str
    stages: tuple[Stage, ...]


class Pipeline:
    """One run of ``config`` into ``out``, reporting on ``sct``'s progress events (a task per
    stage: ``domain``, ``data``, ``base``, ``train:1-sft``, ..., ``eval``).

    Every check (the recipe, the arms, each trainer's settings) is made here, before any work.
    """

    def __init__(self, sct: Sct, config: RunConfig, out: str | Path):
        # absolute: the paths the stages record stay valid for a resume from another directory
        self.sct, self.config, self.out = sct, config, Path(out).resolve()
        self.recipe: Recipe = sct.recipes.get(config.recipe)
        self.arms = self._arms()
        self.settings = trainer_settings(config, sct)
        self._check_config()
        self.config_mapping = config.to_mapping(tuple(self.settings))
        claim_folder(self.out, "run.json", {"config": self.config_mapping},
                     "holds a run with another config; choose another --out or the same config")
        self.stages = ResultLog(self.out / "stages.jsonl")

    # --- arms and checks -----------------------------------------------------------------------
    def _arms(self) -> tuple[Arm, ...]:
        """The models to train: the recipe's one, or one per ``[[arms]]`` entry."""
        data_cot = self.config.data.cot
        if not self.config.arms:
            try:
                for stage in self.recipe.stages:
                    stage.trainer(self.sct)
            except SctError as exc:
                raise ConfigError("recipe", f"recipe '{self.recipe.name}': {exc}") from None
            return (Arm(None, self.recipe, data_cot or self.recipe.cot or "none", self.recipe.stages),)
        arms = []
        for index, cfg in enumerate(self.config.arms):
            recipe = self.sct.recipes.get(cfg.recipe)
            try:
                stages = recipe.stages if cfg.stages is None else tuple(Stage.of(label) for label in cfg.stages)
                for stage in stages:
                    stage.trainer(self.sct)
            except SctError as exc:
                raise ConfigError(f"arms[{index}].stages", str(exc)) from None
            if not stages:
                raise ConfigError(f"arms[{index}].stages", f"arm '{cfg.label}' trains nothing: give it a stage")
            if recipe.method != self.recipe.method:
                raise ConfigError(f"arms[{index}].recipe", f"'{recipe.name}' is evaluated with '{recipe.method}'; "
                                                           f"the run evaluates every arm with '{self.recipe.method}'")
            arms.append(Arm(cfg.label, recipe, cfg.cot or data_cot or recipe.cot or "none", stages))
        return tuple(arms)

    def _check_cots(self) -> None:
        """Every CoT the run names is a registered CoT writer or a data mode (``sct_data.cot_names``),
        reported under the field that names it: ``data.cot``, ``arms[i].cot``, else the recipe."""
        from sct_data import cot_names

        allowed = cot_names(self.sct)
        named = {"data.cot": self.config.data.cot, **{f"arms[{i}].cot": a.cot for i, a in enumerate(self.config.arms)}}
        for field, cot in named.items():
            if cot is not None:
                check_choice(field, cot, allowed)
        for index, arm in enumerate(self.arms):
            if arm.cot not in allowed:  # the recipe's
                raise ConfigError(f"arms[{index}].recipe" if self.config.arms else "recipe",
                                  f"recipe '{arm.recipe.name}' trains on CoT '{arm.cot}', which no plugin registers "
                                  f"(allowed: {', '.join(allowed)})")

    def _check_config(self) -> None:
        self._check_cots()
        authors: dict[str, str | None] = {}
        for index, arm in enumerate(self.arms):
            recipe, config = arm.recipe, self.config
            learners = [stage.label for stage in arm.stages if stage.kind != "sft"]
            if arm.cot == "tool-critique" and learners:
                field = f"arms[{index}].stages" if config.arms else "recipe"
                raise ConfigError(field, f"tool-critique conversations train with sft only: the rollouts of "
                                         f"{', '.join(learners)} would have to call the tools, which sct's RL and DPO "
                                         "trainers do not do")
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
        self._check_generation_lengths()
        domain = self.config.domain
        if domain.induce_model and self.config.data.extra:
            raise ConfigError("data.extra", "extra training problems come from the suites of a built-in domain; an "
                                            f"induced domain has none ({CLEAR_EXTRA})")
        if not domain.induce_model and not Path(domain.name).suffix:  # a built-in domain: check the extra suites now
            extra_entries(self.sct, self.config.data.extra, domain.name)

    def _check_generation_lengths(self) -> None:
        """A model built here has ``base_model.max_position_embeddings`` positions for prompt and
        answer: a generation limit that leaves the prompt none fails every call, so say so now
        (for the evaluation and the stages the run has)."""
        cfg = self.config.base_model
        if cfg.path:
            return
        limits = {"eval.max_tokens": self.config.eval.max_tokens}
        used = {stage.kind for arm in self.arms for stage in arm.stages}
        for kind, settings in self.settings.items():
            sampling = getattr(settings, "sampling", None) if kind in used else None
            if getattr(sampling, "max_new_tokens", None) is not None:
                limits[f"{kind}.sampling.max_new_tokens"] = sampling.max_new_tokens
        for field, tokens in limits.items():
            if tokens >= cfg.max_position_embeddings:
                raise ConfigError(field, f"{tokens} tokens leave no room for the prompt in the context of the model "
                                         f"built here (base_model.max_position_embeddings = "
                                         f"{cfg.max_position_embeddings}): lower it, or raise the context")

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

    # --- the stages ---------------------------------------------------------------------------
    def run(self) -> dict[str, Any]:
        """Run (or resume) every stage; returns the report (also in ``report.json``)."""
        from sct_train import quiet_libraries

        quiet_libraries()
        domain = self._stage("domain", DomainResult, lambda task: self._domain())
        cots = list(dict.fromkeys(arm.cot for arm in self.arms))
        single = self.config.arms == ()
        datas = {cot: self._stage("data" if single else f"data:{cot}", DataResult,
                                  lambda task: self._data(domain, cot, single))
                 for cot in cots}
        _same_problems(datas)
        base = self._stage("base", BaseModel, lambda task: self._base(list(datas.values())))
        trained, finals = self._train_arms(base, datas, single)
        models: list[Model] = [base, *trained]
        evaluation = self._stage("eval", EvalResult, lambda task: self._evaluate(models, datas[cots[0]]))
        arms = [] if single else [{"label": arm.label, "recipe": arm.recipe.name, "cot": arm.cot,
                                   "stages": [s.label for s in arm.stages], "model": final.label}
                                  for arm, final in zip(self.arms, finals)]
        from .report import write_report

        self.sct.emit("note", "report", "writing the report")
        return write_report(self.out, self.config_mapping, self.recipe, domain, datas[cots[0]], models, evaluation,
                            arms=arms, datasets=list(datas.values()))

    def _train_arms(self, base: BaseModel, datas: dict[str, DataResult],
                    single: bool) -> tuple[list[TrainedModel], list[Model]]:
        """Every arm's stages from ``base``, each (CoT, leading stages) trained once; returns the
        trained models in order and each arm's final model."""
        trained: dict[tuple[str, tuple[str, ...]], TrainedModel] = {}
        finals: list[Model] = []
        for arm in self.arms:
            previous: Model = base
            for index, stage in enumerate(arm.stages, 1):
                chain = tuple(s.label for s in arm.stages[:index])
                if (arm.cot, chain) not in trained:
                    name = f"{index}-{stage.label}" if single else f"{arm.cot}/{'+'.join(chain)}"
                    label = f"{previous.label}+{stage.label}" if single else f"{arm.cot}: base+{'+'.join(chain)}"
                    trained[arm.cot, chain] = self._stage(
                        f"train:{name}", TrainedModel,
                        lambda task: self._train(stage, name, label, previous, datas[arm.cot], task))
                previous = trained[arm.cot, chain]
            finals.append(previous)
        return list(trained.values()), finals

    def _stage(self, name: str, kind: type[R], work: Callable[[ProgressTask], R]) -> R:
        """The stage ``name``'s record: from ``stages.jsonl`` when it ran before, else made by
        ``work`` (reporting on its progress task) and logged."""
        if name in self.stages:
            self.sct.emit("note", name, "done before (resumed)")
            return kind.from_json(self.stages.records[name]["result"])
        task = self.sct.progress(name, unit="step" if name.startswith("train:") else "")
        result = work(task)
        self.stages.append({"id": name, "result": result.to_json()})
        task.finish()
        return result

    def _domain(self) -> DomainResult:
        folder = self.out / "domain"
        folder.mkdir(exist_ok=True)
        cfg = self.config.domain
        if cfg.induce_model:
            return self._induce(folder)
        from sct_data import domain_text_of

        text = domain_text_of(self.sct, cfg.name)
        domain = self.sct.parse_domain(text, cfg.name)
        (folder / "domain.pddl").write_text(text, encoding="utf-8")
        builtin = not Path(cfg.name).is_file()
        return DomainResult(name=domain.name, source="built-in" if builtin else "file", file=str(folder / "domain.pddl"),
                            generator=builtin)

    def _induce(self, folder: Path) -> DomainResult:
        from sct_induce import InductionOptions, build_problem, induce, load_input

        cfg = self.config.domain
        description = read_text(cfg.description) if cfg.description else ""
        source = load_input(description, read_text(cfg.demos), cfg.demos)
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
        return DomainResult(name=result.domain.name, source="induced", file=str(folder / "domain.pddl"),
                            generator=False, seeds=tuple(seeds), model=cfg.induce_model)

    def _data(self, domain: DomainResult, cot: str, single: bool) -> DataResult:
        from sct_data import BuildConfig, build_dataset, single_domain_mix

        cfg = self.config.data
        if cfg.mix == "paper":
            from sct_data import PAPER_MIX

            mix = PAPER_MIX if cfg.n == PAPER_MIX.train else PAPER_MIX.scaled(cfg.n)
        else:
            generated = domain.generator  # a suite's families draw the problems; else random walks
            mix = single_domain_mix(
                self.sct, domain=self.config.domain.name if generated else domain.file, problems=domain.seeds,
                sampler="auto", n=cfg.n, held_out=cfg.held_out, weights=cfg.buckets, min_length=cfg.min_length,
                max_length=cfg.max_length, seed=cfg.seed, scramble=10, goal="changed",
                suite=cfg.suite if generated else None,
                distribution="natural" if generated and cfg.lengths == "natural" else "weighted")
            mix = replace(mix, entries=(*mix.entries, *extra_entries(self.sct, cfg.extra, domain.name)))
        folder = self.out / "data" if single else self.out / "data" / cot
        arm = next(arm for arm in self.arms if arm.cot == cot)
        config = BuildConfig(mix=mix, cot=cot, model=self.cot_author(arm), suboptimal=cfg.suboptimal,
                             repeats=cfg.repeats, prompt_style=self.prompt_style)
        result = build_dataset(self.sct, folder, config, workers=cfg.workers)
        splits = [row["split"] for row in result.rows]
        return DataResult(folder=str(folder), cot=cot, prompt_style=self.prompt_style,
                          train=splits.count("train"), held_out=splits.count("held_out"))

    def _base(self, datas: list[DataResult]) -> BaseModel:
        cfg = self.config.base_model
        if cfg.path:
            return BaseModel(label="base", model=cfg.path, built=False)
        from sct_hf import build_tiny_model, conversation_texts
        from sct_train import load_rows

        from sct_sdk.prompts import record_prompt_style

        folder, staging = self.out / "models" / "base", self.out / "models" / "base.tmp"
        shutil.rmtree(staging, ignore_errors=True)
        rows = [row for data in datas for row in load_rows(data.folder, "train")]
        texts = [text for row in rows for text in
                 conversation_texts(row["messages"], json.loads(row["tools"]) if row.get("tools") else None)]
        build_tiny_model(staging, texts, tokenizer=cfg.tokenizer, vocab_size=cfg.vocab_size, hidden_size=cfg.hidden_size,
                         num_layers=cfg.num_layers, num_heads=cfg.num_heads,
                         max_position_embeddings=cfg.max_position_embeddings, seed=cfg.seed)
        record_prompt_style(staging, self.prompt_style)
        shutil.rmtree(folder, ignore_errors=True)
        os.replace(staging, folder)
        return BaseModel(label="base", model=str(folder), built=True, parameters=_parameters(folder),
                         tokenizer=cfg.tokenizer)

    def _train(self, stage: Stage, name: str, label: str, previous: Model, data: DataResult,
               task: ProgressTask) -> TrainedModel:
        trainer = self.sct.trainers.get(stage.kind)
        output_dir = str(self.out / "models" / name)
        fields = {"model": previous.model, "data": data.folder, "output_dir": output_dir}
        if stage.objective is not None:
            fields["objective"] = stage.objective
        result = trainer.train(replace(self.settings[stage.kind], **fields), self.sct, task)
        return TrainedModel.of(result, label=label, stage=stage.label, start=previous.label, output_dir=output_dir)

    def _evaluate(self, models: list[Model], data: DataResult) -> EvalResult:
        """Every model on the held-out split and the suites (one progress task per model and source)."""
        from sct_eval import EvalOptions, Method, evaluate

        cfg = self.config.eval
        evaluated = models if cfg.base or len(models) == 1 else models[1:]
        specs = [m.model for m in evaluated] + list(cfg.models)
        method = Method.of(self.recipe.method, cfg.k)
        result = evaluate(self.sct, specs, [data.folder, *cfg.suites], [method], self.out / "eval", n=cfg.n,
                          options=EvalOptions(max_tokens=cfg.max_tokens, concurrency=1),
                          plots=False,  # the report draws its own, with the models' labels
                          names={m.model: m.label for m in models})
        return EvalResult(folder=str(result.out), summary=result.summary,
                          files={k: str(v) for k, v in result.files.items()})


#: how to train on the run's own problems alone (the embedded default adds Blocksworld towers)
CLEAR_EXTRA = "set data.extra = [] to train on the run's domain alone"


def extra_entries(sct: Sct, extra: tuple, domain: str) -> list[Any]:
    """A training-only mix entry per ``[[data.extra]]`` table, lengths as its suite's families draw
    them; each suite must be registered and draw problems of ``domain``."""
    from sct_data import MixEntry

    def files(suite: str) -> list[str]:
        return [f.removesuffix(".pddl") for f in sct.suites.get(suite).domain_files]

    entries = []
    for index, table in enumerate(extra):
        if table.suite not in sct.suites:
            mine = ", ".join(name for name in sct.suites.names() if files(name) == [domain]) or "none"
            raise ConfigError(f"data.extra[{index}].suite", f"unknown suite '{table.suite}' "
                                                            f"(suites of '{domain}': {mine})")
        if files(table.suite) != [domain]:
            raise ConfigError(f"data.extra[{index}].suite", f"suite '{table.suite}' draws problems of "
                                                            f"{', '.join(files(table.suite))}, not of the run's "
                                                            f"domain '{domain}' ({CLEAR_EXTRA})")
        entries.append(MixEntry(table.suite, table.n, 0, suite=table.suite, distribution="natural", max_length=60))
    return entries


def _same_problems(datas: dict[str, DataResult]) -> None:
    """Arms compare CoT writers on the same problems: every dataset must hold the same ones."""
    from sct_train import load_rows

    if len(datas) < 2:
        return
    seen = {cot: [(r["id"], r["problem_pddl"]) for split in ("train", "held_out") for r in load_rows(d.folder, split)]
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

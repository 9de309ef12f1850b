"""Trainers are a plugin kind: a plugin's trainer runs as a stage of ``sct run``; stage kinds and
RL objectives come from what is registered."""

import json
import shutil
from dataclasses import dataclass, replace
from pathlib import Path

import pytest

from sct_sdk import Sct, create_plugin_manager, hookimpl
from sct_sdk.errors import ConfigError, SctError
from sct_sdk.recipes import Recipe, Stage
from sct_sdk.trainers import Trainer, TrainResult


@dataclass(frozen=True)
class CopySettings:
    model: str
    data: str
    output_dir: str
    steps: int = 2


class CopyTrainer:
    """Trains nothing: copies the model to ``output_dir/final``, one logged step at a time."""

    kind = "copy"
    settings_type = CopySettings

    def objectives(self, sct):
        return ()

    def train(self, settings, sct, progress):
        final = Path(settings.output_dir) / "final"
        shutil.copytree(settings.model, final, dirs_exist_ok=True)
        log = []
        for step in range(1, settings.steps + 1):
            log.append({"step": step, "loss": 1.0 / step})
            progress.update(step, settings.steps, info=f"loss {log[-1]['loss']:.3g}")
        return TrainResult(kind=self.kind, model=str(final), global_step=settings.steps, train_loss=0.5,
                           throughput={"tokens": 0, "steps": settings.steps, "seconds": 0.0, "tokens_per_second": None,
                                       "steps_per_second": None}, log=log)


class CopyPlugin:
    @hookimpl
    def sct_register_trainers(self, sct, register):
        register(CopyTrainer())

    @hookimpl
    def sct_register_recipes(self, sct, register):
        register(Recipe("COPY", "the base model, copied by a plugin's trainer", cot="none", stages=(Stage("copy"),)))


class Events:
    def __init__(self):
        self.seen = []

    @hookimpl
    def sct_on_event(self, event):
        self.seen.append((event.kind, event.stage, event.current))


def test_the_built_in_trainers_are_registered(sct):
    assert [t.kind for t in sct.trainers] == ["sft", "rl", "dpo"]
    assert all(isinstance(t, Trainer) for t in sct.trainers)
    assert isinstance(CopyTrainer(), Trainer)


def test_a_train_result_reads_back_its_summary():
    result = TrainResult(kind="rl", model="out/final", global_step=3, train_loss=0.25, throughput={"seconds": 1.0},
                         log=[{"step": 1, "loss": 0.5}], resumed_from="checkpoint-2", settings={"model": "m"},
                         prompt_style="compact", dual_log="out/dual.jsonl", extra={"rows": 12, "objective": "cpo"})
    summary = result.to_json()
    assert summary["rows"] == 12 and summary["dual_log"] == "out/dual.jsonl" and "extra" not in summary
    assert summary["prompt_style"] == "compact"
    assert TrainResult.from_json(json.loads(json.dumps(summary))) == result
    sft = TrainResult(kind="sft", model="m", global_step=1, train_loss=None, throughput={})
    assert "dual_log" not in sft.to_json() and TrainResult.from_json(sft.to_json()) == sft


class Brevity:
    @hookimpl
    def sct_register_reward_functions(self, sct, register):
        def brevity_reward(prompts, completions, **columns):
            return [-float(len(c)) for c in completions]

        register(brevity_reward)


def test_rl_objectives_are_those_of_the_registered_reward_functions(sct):
    rl = sct.trainers.get("rl")
    assert rl.objectives(sct) == ("cpo", "goal_fraction", "lccs", "success")
    with_brevity = Sct(create_plugin_manager(plugins=[Brevity()]))
    assert rl.objectives(with_brevity) == ("cpo", "brevity", "goal_fraction", "lccs", "success")
    assert Stage("rl", "brevity").trainer(with_brevity) is with_brevity.trainers.get("rl")
    with pytest.raises(SctError, match="a stage of kind 'rl' needs an objective out of cpo, goal_fraction, lccs, success, "
                                       "not 'brevity'"):
        Stage("rl", "brevity").trainer(sct)
    alone = Sct(create_plugin_manager(plugins=[Brevity()], env={"SCT_DISABLE_PLUGINS": "rewards"}))
    assert alone.trainers.get("rl").objectives(alone) == ("brevity",)  # no R and C: no cpo
    from sct_run.config import load_run_config, trainer_settings

    with pytest.raises(ConfigError, match="config field 'rl.objective': 'cpo' is not allowed \\(allowed: brevity\\)"):
        trainer_settings(load_run_config(None), alone)
    assert trainer_settings(load_run_config(None, {"rl": {"objective": "brevity"}}), alone)["rl"].objective == "brevity"


def test_stage_kinds_are_the_registered_trainers(sct):
    with pytest.raises(SctError, match="unknown stage kind 'copy' \\(allowed: sft, rl, dpo\\)"):
        Stage("copy").trainer(sct)
    with pytest.raises(SctError, match="a stage of kind 'sft' takes no objective"):
        Stage("sft", "cpo").trainer(sct)
    with pytest.raises(SctError, match="a stage of kind 'rl' needs an objective out of cpo, goal_fraction, lccs, success, not None"):
        Stage.of("rl").trainer(sct)
    plugged = Sct(create_plugin_manager(plugins=[CopyPlugin()]))
    assert isinstance(Stage("copy").trainer(plugged), CopyTrainer)


def test_a_plugins_trainer_runs_as_a_stage_of_sct_run(tmp_path):
    pytest.importorskip("torch")
    from sct_run.config import load_run_config
    from sct_run.pipeline import Pipeline
    from sct_sdk.configs import merge
    from sct_train import parse_overrides

    from .test_run import TOY

    events = Events()
    sct = Sct(create_plugin_manager(plugins=[CopyPlugin(), events]))
    overrides = merge(parse_overrides((*TOY, "eval.suites=[]", "copy.steps=3")), {"recipe": "COPY"})
    config = load_run_config(None, overrides)
    with pytest.raises(ConfigError, match="config field 'copy.stepz': unknown field \\(allowed: model, data, output_dir, steps\\)"):
        Pipeline(sct, load_run_config(None, merge(overrides, {"copy": {"stepz": 1}})), tmp_path / "bad")
    with pytest.raises(ConfigError, match="config field 'copy': unknown field .* or a table of a trainer kind: sft, rl, dpo"):
        Pipeline(Sct(), replace(config, recipe="SCT"), tmp_path / "bad")  # without the plugin: nobody's table
    with pytest.raises(ConfigError, match="config field 'arms\\[0\\].stages': unknown stage kind 'ppo' "
                                          "\\(allowed: copy, sft, rl, dpo\\)"):
        Pipeline(sct, load_run_config(None, merge(overrides, {"arms": [{"label": "a", "stages": ["ppo"]}]})),
                 tmp_path / "bad")
    assert not (tmp_path / "bad").exists()

    out = tmp_path / "out"
    report = Pipeline(sct, config, out).run()
    assert [m["label"] for m in report["models"]] == ["base", "base+copy"]
    assert [r["label"] for r in report["results"]] == ["base", "base+copy"]
    assert report["config"]["copy"] == {"steps": 3} and report["config"]["dpo"]["limit"] == 200
    stages = {r["id"]: r["result"] for r in map(json.loads, (out / "stages.jsonl").read_text().splitlines())}
    assert list(stages) == ["domain", "data", "base", "train:1-copy", "eval"]
    record = stages["train:1-copy"]
    assert (record["stage"], record["from"], record["global_step"]) == ("copy", "base", 3)
    assert record["model"] == str(out / "models" / "1-copy" / "final") and record["dual_log"] is None
    assert [e["step"] for e in record["log"]] == [1, 2, 3]
    assert ("advance", "train:1-copy", 3) in events.seen and ("finish", "train:1-copy", None) in events.seen
    assert "| base+copy | 3 | 0 | - |" in (out / "report.md").read_text()
    again = Events()
    resumed = Pipeline(Sct(create_plugin_manager(plugins=[CopyPlugin(), again])), config, out).run()
    assert resumed["models"] == report["models"]
    assert ("note", "train:1-copy", None) in again.seen and not [e for e in again.seen if e[0] == "advance"]

"""``sct run``: the whole pipeline at toy scale, its report, resuming, and config errors."""

import contextlib
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("torch")
pytest.importorskip("trl")

from click.testing import CliRunner  # noqa: E402

from sct_cli.main import cli  # noqa: E402
from sct_run.config import RunConfig, load_run_config, trainer_settings  # noqa: E402
from sct_sdk import Sct, create_plugin_manager, hookimpl  # noqa: E402
from sct_sdk.configs import merge  # noqa: E402
from sct_sdk.errors import ConfigError, SctError  # noqa: E402
from sct_train import parse_overrides  # noqa: E402

#: the embedded default shrunk to seconds: 24 problems (and 4 towers), a 1-layer model, a few steps per stage
TOY = ["data.n=24", 'data.extra=[{suite = "bw-small-gather", n = 4}]', "data.held_out=0.2", "data.workers=1", "base_model.hidden_size=32", "base_model.num_layers=1",
       "base_model.num_heads=2", "base_model.vocab_size=600", "sft.max_steps=4", "sft.save_steps=2",
       "sft.logging_steps=1", "rl.max_steps=2", "rl.save_steps=1", "rl.sampling.max_new_tokens=24",
       "eval.n=3", "eval.max_tokens=40", "eval.base=true"]


def toy_args(out, *extra):
    args = ["run", "--out", str(out)]
    for value in (*TOY, *extra):
        args += ["--set", value]
    return args


@pytest.fixture(scope="module")
def toy_run(tmp_path_factory):
    """The toy run, started with a relative ``--out`` (the resume test goes on from elsewhere)."""
    out = tmp_path_factory.mktemp("run") / "toy"
    with contextlib.chdir(out.parent):
        result = CliRunner().invoke(cli, toy_args("toy"))
    assert result.exit_code == 0, result.output
    return out, result


def test_run_writes_the_report(toy_run):
    out, result = toy_run
    assert result.stdout.strip() == str(out / "report.md")
    report = json.loads((out / "report.json").read_text())
    assert report["recipe"]["name"] == "SCT" and report["recipe"]["stages"] == ["sft", "rl-cpo"]
    assert [m["label"] for m in report["models"]] == ["base", "base+sft", "base+sft+rl-cpo"]
    assert [r["label"] for r in report["results"]] == ["base", "base+sft", "base+sft+rl-cpo"]
    assert report["data"]["cot"] == "none" and report["data"]["train"] == 28
    for run in report["results"]:  # 3 held-out problems and 3 of bw-classic
        assert run["overall"]["n"] == 6 and run["method"] == "direct"
        assert set(run["suites"]) == {"blocksworld", "bw-classic"}
    records = [json.loads(line) for line in (out / "eval" / "results.jsonl").read_text().splitlines()]
    assert len(records) == 18
    assert {r["model_name"] for r in records} == {"base", "base+sft", "base+sft+rl-cpo"}
    assert report["data"]["prompt_style"] == "compact"
    for stage in ("base", "1-sft/final", "2-rl-cpo/final"):
        assert json.loads((out / "models" / stage / "sct_prompt.json").read_text()) == {"prompt_style": "compact"}
    markdown = (out / "report.md").read_text()
    assert "| model | blocksworld | bw-classic | overall | tokens | tokens / solved |" in markdown
    assert "prompt style `compact`" in markdown and "## What each stage added" in markdown
    assert "- `base+sft` against `base`: overall success" in markdown
    assert "| base+sft+rl-cpo |" in markdown and "the recipe's is `symbolic`" in markdown
    assert "- `base+sft+rl-cpo` constraint: mean cost C per completion" in markdown
    for png in ("results.png", "training.png"):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"
    for stage in ("1-sft", "2-rl-cpo"):
        assert (out / "models" / stage / "final" / "config.json").is_file()
    assert len((out / "models" / "2-rl-cpo" / "dual.jsonl").read_text().splitlines()) == 2
    for label in ("base", "base+sft", "base+sft+rl-cpo"):
        assert f"{label}: success rate" in result.stderr


def test_the_report_says_where_the_cpo_cost_and_multiplier_went():
    from sct_run.report import constraint_line

    log = [{"step": i, "loss": 0.1, "cpo/cost": cost, "cpo/multiplier": mu, "cpo/cost_limit": 0.25}
           for i, (cost, mu) in enumerate([(2.0, 1.0), (1.0, 1.1), (0.5, 1.12), (0.2, 1.1)], 1)]
    assert constraint_line("base+sft+rl-cpo", log) == (
        "- `base+sft+rl-cpo` constraint: mean cost C per completion 2.00 over the first 1 logged steps, "
        "0.20 over the last 1 (fell; within the limit d = 0.25); multiplier 1.00 -> 1.10 (highest 1.12)")
    assert constraint_line("base+sft", [{"step": 1, "loss": 0.3}]) == ""


def test_a_second_run_resumes_every_stage(toy_run, tmp_path, monkeypatch):
    out, _ = toy_run
    monkeypatch.chdir(tmp_path)  # not where the run began: the recorded paths must still hold
    trained = (out / "models" / "1-sft" / "train.json").stat().st_mtime_ns
    again = CliRunner().invoke(cli, toy_args(out))
    assert again.exit_code == 0, again.output
    for stage in ("domain", "data", "base", "train:1-sft", "train:2-rl-cpo", "eval"):
        assert f"{stage}: done before (resumed)" in again.stderr
    assert (out / "models" / "1-sft" / "train.json").stat().st_mtime_ns == trained
    assert len((out / "eval" / "results.jsonl").read_text().splitlines()) == 18


def test_a_stage_resumed_from_another_directory_finds_what_earlier_stages_wrote(toy_run, tmp_path, monkeypatch):
    """The run began with a relative ``--out``; the evaluation, redone from elsewhere, reads
    the data folder and models by the paths the earlier stages recorded."""
    out, _ = toy_run
    stages = out / "stages.jsonl"
    lines = stages.read_text().splitlines(keepends=True)
    assert json.loads(lines[-1])["id"] == "eval"
    stages.write_text("".join(lines[:-1]))
    monkeypatch.chdir(tmp_path)
    again = CliRunner().invoke(cli, toy_args(out))
    assert again.exit_code == 0, again.output
    assert "eval: done before (resumed)" not in again.stderr and "train:2-rl-cpo: done before (resumed)" in again.stderr
    assert stages.read_text().splitlines(keepends=True) == lines
    assert len((out / "eval" / "results.jsonl").read_text().splitlines()) == 18


def test_another_config_in_the_same_folder_is_refused(toy_run):
    out, _ = toy_run
    result = CliRunner().invoke(cli, toy_args(out, "sft.learning_rate=0.5"))
    assert result.exit_code == 2
    assert result.stderr.strip() == f"error: {out} holds a run with another config; choose another --out or the same config"


KILL_IN_SFT = """
import os, signal, sys
from sct_sdk import Sct, create_plugin_manager, hookimpl
from sct_run.config import load_run_config
from sct_run.pipeline import Pipeline
from sct_train import parse_overrides
class Kill:
    @hookimpl
    def sct_on_event(self, event):
        if event.kind == "advance" and event.stage == "train:1-sft" and event.current == 3:
            os.kill(os.getpid(), signal.SIGKILL)
sct = Sct(create_plugin_manager(plugins=[Kill()]))
Pipeline(sct, load_run_config(None, parse_overrides(tuple(sys.argv[2:]))), sys.argv[1]).run()
"""


@pytest.mark.slow  # the toy pipeline in a child process, then again to its end (about 16 s of CPU)
def test_a_run_killed_during_training_resumes_there(tmp_path):
    out = tmp_path / "killed"
    killed = subprocess.run([sys.executable, "-c", KILL_IN_SFT, str(out), *TOY], capture_output=True, text=True)
    assert killed.returncode == -9, killed.stderr[-2000:]
    stages = [json.loads(line)["id"] for line in (out / "stages.jsonl").read_text().splitlines()]
    assert stages == ["domain", "data", "base"]
    assert (out / "models" / "1-sft" / "checkpoint-2").is_dir()
    result = CliRunner().invoke(cli, toy_args(out))
    assert result.exit_code == 0, result.output
    sft = json.loads((out / "models" / "1-sft" / "train.json").read_text())
    assert sft["resumed_from"] == "checkpoint-2" and sft["global_step"] == 4
    assert "data: done before (resumed)" in result.stderr and "train:1-sft: done\n" in result.stderr


ARMS = [{"label": "plan", "recipe": "SCT_SFT", "cot": "none"},
        {"label": "plan+cpo", "recipe": "SCT", "cot": "none"},
        {"label": "symbols", "recipe": "SCT_SFT", "cot": "symbol-only"},
        {"label": "plan+dpo", "stages": ["sft", "dpo"], "cot": "none"}]


class Starts:
    """The names of the progress tasks that start."""

    def __init__(self):
        self.names = []

    @hookimpl
    def sct_on_event(self, event):
        if event.kind == "start":
            self.names.append(event.stage)


@pytest.mark.slow  # four arms: two datasets, SFT twice, CPO, DPO, five evaluations (about 12 s of CPU)
def test_arms_train_side_by_side_on_the_same_problems_and_share_stages(tmp_path):
    from sct_run.pipeline import Pipeline
    from sct_train import load_rows

    overrides = merge(parse_overrides((*TOY, "dpo.limit=3", "dpo.max_steps=1", "dpo.sampling.max_new_tokens=24",
                                       "eval.base=false")), {"arms": ARMS})
    starts = Starts()
    report = Pipeline(Sct(create_plugin_manager(plugins=[starts])), load_run_config(None, overrides),
                      tmp_path / "out").run()
    assert [(a["label"], a["model"]) for a in report["arms"]] == [
        ("plan", "none: base+sft"), ("plan+cpo", "none: base+sft+rl-cpo"), ("symbols", "symbol-only: base+sft"),
        ("plan+dpo", "none: base+sft+dpo")]
    assert [m["label"] for m in report["models"]] == ["base", "none: base+sft", "none: base+sft+rl-cpo",
                                                      "symbol-only: base+sft", "none: base+sft+dpo"]
    assert [r["label"] for r in report["results"]] == [m["label"] for m in report["models"]][1:]
    stages = ("domain", "data:", "base", "train:", "eval")
    assert [name for name in starts.names if name.startswith(stages)] == [
        "domain", "data:none", "data:symbol-only", "base", "train:none/sft", "train:none/sft+rl-cpo",
        "train:symbol-only/sft", "train:none/sft+dpo", "eval"]  # one SFT on plans for three arms
    out = tmp_path / "out"
    plans, symbols = (load_rows(out / "data" / cot, "held_out") for cot in ("none", "symbol-only"))
    assert [r["problem_pddl"] for r in plans] == [r["problem_pddl"] for r in symbols]
    assert symbols[0]["messages"][-1]["content"].startswith("Static: ") and "State 0: " in symbols[0]["messages"][-1]["content"]
    assert plans[0]["messages"][-1]["content"].startswith("<FINAL>")
    for folder in ("none/sft", "none/sft+rl-cpo", "symbol-only/sft", "none/sft+dpo"):
        assert (out / "models" / folder / "final" / "config.json").is_file()
    markdown = (out / "report.md").read_text()
    assert "## Arms" in markdown and "- 4 arms (below); evaluated with `direct`" in markdown
    assert "| arm | recipe | CoT | stages | blocksworld | bw-classic | overall | tokens / solved |" in markdown
    assert "| plan+dpo | SCT | `none` | sft -> dpo | " in markdown
    assert "| symbols | SCT_SFT | `symbol-only` | sft | " in markdown
    assert "- `none: base+sft+dpo` against `none: base+sft`: overall success" in markdown
    assert "- `none: base+sft`: overall success" in markdown and "`base` was not evaluated" in markdown


def test_arms_refuse_datasets_that_hold_different_problems(tmp_path):
    from sct_run.pipeline import _same_problems
    from sct_run.results import DataResult

    def dataset(cot, problem):
        folder = tmp_path / cot
        folder.mkdir()
        row = {"id": "p-1", "problem_pddl": problem, "messages": [{"role": "user", "content": "q"},
                                                                  {"role": "assistant", "content": "a"}]}
        for split in ("train", "held_out"):
            (folder / f"{split}.jsonl").write_text(json.dumps(row) + "\n")
        return DataResult(folder=str(folder), cot=cot, prompt_style="compact", train=1, held_out=1)

    _same_problems({"none": dataset("none", "(p1)"), "compact": dataset("compact", "(p1)")})
    with pytest.raises(SctError, match="the datasets of CoT 'none' and 'symbol-only' hold different problems"):
        _same_problems({"none": dataset("none2", "(p1)"), "symbol-only": dataset("symbol-only", "(p2)")})


@pytest.mark.parametrize("arms, field, message", [
    ([{"label": "a", "stages": ["sft", "ppo"]}], "arms[0].stages", "unknown stage kind 'ppo' (allowed: sft, rl, dpo)"),
    ([{"label": "a", "stages": ["rl-adam"]}], "arms[0].stages",
     "a stage of kind 'rl' needs an objective out of cpo, goal_fraction, lccs, success, not 'adam'"),
    ([{"label": "a", "stages": ["sft-cpo"]}], "arms[0].stages", "a stage of kind 'sft' takes no objective"),
    ([{"label": "a"}, {"label": "a", "cot": "compact"}], "arms", "arm labels repeat: a, a"),
    ([{"label": "a", "cot": "verse"}], "arms[0].cot",
     "'verse' is not allowed (allowed: compact, llm, symbol-only, symbolic, none, tool-critique)"),
    ([{"label": "a", "recipe": "SCT_PPO"}], None, "unknown recipe 'SCT_PPO'"),
    ([{"label": "a", "stages": []}], "arms[0].stages", "arm 'a' trains nothing: give it a stage"),
    ([{"label": "a", "recipe": "Majority-Vote", "stages": ["sft"]}], "arms[0].recipe",
     "'Majority-Vote' is evaluated with 'majority-vote'; the run evaluates every arm with 'direct'"),
])
def test_arm_errors_name_the_field(tmp_path, arms, field, message):
    from sct_run.pipeline import Pipeline

    with pytest.raises(SctError) as info:
        Pipeline(Sct(), load_run_config(None, {"arms": arms}), tmp_path / "out")
    assert message in str(info.value)
    if field:
        assert str(info.value).startswith(f"config field '{field}'")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("overrides, message", [
    ({"data": {"nn": 3}}, "config field 'data.nn': unknown field (allowed: mix, n, held_out, cot"),
    ({"data": {"extra": [{"suite": "bw-small-gather", "n": 0}]}}, "config field 'data.extra[0].n': must be at least 1"),
    ({"data": {"mix": "paper", "extra": [{"suite": "bw-small-gather", "n": 5}]}},
     "config field 'data.extra': extra training problems go with mix = \"domain\" (the paper's mix is fixed; "
     "set data.extra = [] with it)"),
    ({"data": {"held_out": 0}}, "config field 'data.held_out': 0.0 is not in (0, 1)"),
    ({"base_model": {"tokenizer": "char"}}, "config field 'base_model.tokenizer': 'char' is not allowed (allowed: word, bpe)"),
    ({"base_model": {"prompt_style": "verse"}},
     "config field 'base_model.prompt_style': 'verse' is not allowed (allowed: paper, compact)"),
    ({"data": {"cot": "none", "lengths": "long"}}, "config field 'data.lengths': 'long' is not allowed (allowed: buckets, natural)"),
    ({"data": {"n": 100, "held_out": 0.1}, "eval": {"n": 200}},
     "config field 'eval.n': the evaluation asks for 200 held-out problems but the held-out split has 11"),
    ({"eval": {"suites": 3}}, "config field 'eval.suites': expected a list, got 3"),
    ({"recipes": "SCT"}, "config field 'recipes': unknown field (allowed: recipe, teacher, domain"),
])
def test_config_errors_name_the_field(overrides, message):
    with pytest.raises(ConfigError) as info:
        load_run_config(None, overrides)
    assert message in str(info.value)


def test_cot_names_are_the_registered_writers_and_the_data_modes(sct, tmp_path):
    """``data.cot``, ``arms[i].cot`` and a recipe's CoT are checked against the Sct's CoT writers
    (sorted), then ``none`` and ``tool-critique``, before any work; a plugin's writer is one."""
    from sct_run.pipeline import Pipeline
    from sct_sdk.recipes import Recipe, Stage

    class Plugin:
        @hookimpl
        def sct_register_cot_writers(self, register):
            register(replace(sct.cot_writers.get("compact"), name="haiku"))

        @hookimpl
        def sct_register_recipes(self, register):
            register(Recipe("ODD", "trains on a writer nobody registers", cot="odd", stages=(Stage("sft"),)))

    def refused(sct, overrides):
        with pytest.raises(ConfigError) as info:
            Pipeline(sct, load_run_config(None, overrides), tmp_path / "refused")
        assert not (tmp_path / "refused").exists()
        return str(info.value)

    allowed = "(allowed: compact, llm, symbol-only, symbolic, none, tool-critique)"
    assert refused(sct, {"data": {"cot": "poetry"}}) == f"config field 'data.cot': 'poetry' is not allowed {allowed}"
    assert refused(sct, {"data": {"cot": "haiku"}}) == f"config field 'data.cot': 'haiku' is not allowed {allowed}"
    assert refused(sct, {"arms": [{"label": "a"}, {"label": "b", "cot": "haiku"}]}) == (
        f"config field 'arms[1].cot': 'haiku' is not allowed {allowed}")
    extended = Sct(create_plugin_manager(plugins=[Plugin()]))
    assert refused(extended, {"recipe": "ODD", "data": {"cot": None}}) == (
        "config field 'recipe': recipe 'ODD' trains on CoT 'odd', which no plugin registers (allowed: compact, "
        "haiku, llm, symbol-only, symbolic, none, tool-critique)")
    run = Pipeline(extended, load_run_config(None, {"data": {"cot": "haiku"}}), tmp_path / "run")
    assert [arm.cot for arm in run.arms] == ["haiku"]
    arms = Pipeline(extended, load_run_config(None, {"arms": [{"label": "h", "cot": "haiku"}, {"label": "n"}]}),
                    tmp_path / "arms")
    assert [arm.cot for arm in arms.arms] == ["haiku", "none"]


@pytest.mark.parametrize("overrides, message", [
    ({"sft": {"learning_rate": "x"}}, "config field 'sft.learning_rate': expected a number, got 'x'"),
    ({"rl": {"model": "m"}}, "config field 'rl.model': is set by the pipeline; leave it out of the config"),
    ({"rl": {"num_generations": 3}}, "config field 'rl.num_generations': 3 does not divide the batch"),
    ({"rl": {"objective": "ppo"}},
     "config field 'rl.objective': 'ppo' is not allowed (allowed: cpo, goal_fraction, lccs, success)"),
    ({"ppo": {"epochs": 1}}, "config field 'ppo': unknown field (allowed: recipe, teacher, domain, data, base_model, "
                             "eval, arms, or a table of a trainer kind: sft, rl, dpo)"),
    ({"eval": {"max_tokens": 1024}}, "config field 'eval.max_tokens': 1024 tokens leave no room for the prompt in the "
                                     "context of the model built here (base_model.max_position_embeddings = 1024)"),
    ({"rl": {"sampling": {"max_new_tokens": 2048}}, "base_model": {"max_position_embeddings": 512}},
     "config field 'rl.sampling.max_new_tokens': 2048 tokens leave no room for the prompt"),
    ({"data": {"extra": [{"suite": "bw-nope", "n": 5}]}},
     "config field 'data.extra[0].suite': unknown suite 'bw-nope' (suites of 'blocksworld': bw-classic, bw-hard, "
     "bw-hard-reorder, bw-hard-stack, bw-hard-unstack, bw-small, bw-small-gather)"),
    ({"data": {"extra": [{"suite": "bw-small-gather", "n": 5}, {"suite": "prepare-experiment", "n": 5}]}},
     "config field 'data.extra[1].suite': suite 'prepare-experiment' draws problems of prepare-experiment, "
     "not of the run's domain 'blocksworld' (set data.extra = [] to train on the run's domain alone)"),
    ({"domain": {"induce_model": "m", "demos": "d.json"}, "data": {"extra": [{"suite": "bw-small-gather", "n": 5}]}},
     "config field 'data.extra': extra training problems come from the suites of a built-in domain; an induced "
     "domain has none (set data.extra = [] to train on the run's domain alone)"),
    ({"data": {"cot": "tool-critique"}}, "config field 'recipe': tool-critique conversations train with sft only: "
                                         "the rollouts of rl-cpo would have to call the tools"),
    ({"arms": [{"label": "c", "cot": "tool-critique", "stages": ["sft", "dpo"]}]},
     "config field 'arms[0].stages': tool-critique conversations train with sft only: the rollouts of dpo"),
])
def test_trainer_tables_are_checked_against_the_registered_trainers_before_any_work(sct, tmp_path, overrides, message):
    from sct_run.pipeline import Pipeline

    config = load_run_config(None, overrides)  # a table is a trainer's: checked with the trainers
    with pytest.raises(ConfigError) as info:
        Pipeline(sct, config, tmp_path / "out")
    assert message in str(info.value)
    assert not (tmp_path / "out").exists()


def test_config_file_errors_start_with_the_file(tmp_path):
    config = tmp_path / "run.toml"
    config.write_text('recipe = "SCT"\n[sft]\nepochs = "many"\n')
    result = CliRunner().invoke(cli, ["run", "--config", str(config), "--out", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"error: {config}: config field 'sft.epochs': expected a number, got 'many'"
    config.write_text('[sft]\nepochs = 1\n')
    loaded = load_run_config(str(config))
    settings = trainer_settings(loaded, Sct())["sft"]
    assert loaded.trainers == {"sft": {"epochs": 1}} and settings.learning_rate == 1e-5  # the paper's
    assert (settings.epochs, settings.model, settings.output_dir) == (1.0, "", "")  # the pipeline sets model, ...


def test_recipe_problems_are_reported_before_any_work(tmp_path):
    runner = CliRunner()
    unknown = runner.invoke(cli, ["run", "--recipe", "SCT_PPO", "--out", str(tmp_path / "a")])
    assert unknown.exit_code == 2 and "unknown recipe 'SCT_PPO' (available: 30B-Distill, Majority-Vote" in unknown.stderr
    teacher = runner.invoke(cli, ["run", "--recipe", "30B-Distill", "--out", str(tmp_path / "b")])
    assert teacher.exit_code == 2
    assert "config field 'teacher': recipe '30B-Distill' distils CoT from a teacher" in teacher.stderr
    distill = runner.invoke(cli, ["run", "--recipe", "Self-Distill", "--out", str(tmp_path / "c")])
    assert "config field 'base_model.path'" in distill.stderr
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


@pytest.mark.parametrize("overrides, extra", [
    ({}, [("bw-small-gather", 1000)]),
    ({"domain": {"name": "blocksworld"}}, [("bw-small-gather", 1000)]),  # the same domain keeps them
    ({"domain": {"name": "lamps"}}, []),  # the default's towers are Blocksworld's: another domain drops them
    ({"domain": {"name": "blocksworld", "induce_model": "m", "demos": "d.json"}}, []),
    ({"data": {"mix": "paper"}}, []),
    ({"domain": {"name": "lamps"}, "data": {"extra": [{"suite": "lamps", "n": 3}]}}, [("lamps", 3)]),  # as set
])
def test_the_embedded_defaults_towers_go_with_its_domain(overrides, extra):
    config = load_run_config(None, overrides)
    assert [(e.suite, e.n) for e in config.data.extra] == extra


def test_embedded_default_is_the_cpu_scale_sct_recipe(sct):
    config = load_run_config(None)
    assert isinstance(config, RunConfig) and config.recipe == "SCT" and config.data.cot == "none"
    assert config.domain.name == "blocksworld" and config.base_model.path is None
    settings = trainer_settings(config, sct)
    assert settings["rl"].objective == "cpo" and settings["sft"].max_steps == 2200 and settings["dpo"].limit == 200
    # issue 9: 3-5 blocks like bw-classic's families, at least 200 held out, evaluated on bw-classic too
    assert (config.data.suite, config.data.lengths, config.data.held_out_count) == ("bw-small", "natural", 316)
    assert [(e.suite, e.n) for e in config.data.extra] == [("bw-small-gather", 1000)]  # towers: training only
    assert config.eval.n >= 200 and config.eval.suites == ("bw-classic",)
    assert (config.base_model.tokenizer, config.base_model.hidden_size, config.base_model.num_layers) == ("word", 192, 4)
    with pytest.raises(SctError):
        load_run_config(str(Path("/nonexistent/run.toml")))


CONFIGS = Path(__file__).resolve().parents[1] / "configs"


def test_show_default_prints_the_embedded_default(tmp_path):
    result = CliRunner().invoke(cli, ["run", "--show-default"])
    assert result.exit_code == 0 and result.stdout.startswith("# The embedded default of `sct run`")
    shown = tmp_path / "shown.toml"
    shown.write_text(result.stdout)
    assert load_run_config(str(shown)) == load_run_config(None)


def test_configs_folder_holds_loadable_paper_configs(sct):
    paper = load_run_config(str(CONFIGS / "run-paper.toml"))
    assert paper.data.mix == "paper" and paper.base_model.path == "Qwen/Qwen3-4B"
    settings = trainer_settings(paper, sct)
    sft = settings["sft"]
    assert (sft.epochs, sft.learning_rate, sft.per_device_batch_size, sft.gradient_accumulation_steps) == (5, 1e-5, 2, 2)
    rl = settings["rl"]
    assert (rl.learning_rate, rl.beta, rl.cost_limit, rl.sampling.temperature) == (1e-6, 0.1, 0.25, 0.6)
    claims = load_run_config(str(CONFIGS / "run-claims.toml"))
    assert [(a.label, a.cot) for a in claims.arms] == [("plan-only", "none"), ("symbol-only", "symbol-only"),
                                                       ("cot", "compact"), ("cot+cpo", "compact"), ("cot+dpo", "compact")]
    # the session-6 default's problems (before the gather extra), each arm's CoT
    assert claims.data == replace(load_run_config(None).data, cot=None, extra=())
    critique = load_run_config(str(CONFIGS / "run-critique.toml"))
    assert (critique.recipe, [(a.cot, a.stages) for a in critique.arms]) == ("SCT+Critique", [("tool-critique", ("sft",))])
    assert critique.data == replace(load_run_config(None).data, cot=None)  # the default's problems as conversations
    assert trainer_settings(critique, sct)["sft"].max_steps == trainer_settings(load_run_config(None), sct)["sft"].max_steps
    from sct_sdk.configs import load_config
    from sct_train.settings import DPOSettings, RLSettings, SFTSettings

    for name, cls in (("paper-sft", SFTSettings), ("paper-cpo", RLSettings), ("paper-dpo", DPOSettings)):
        assert load_config(cls, CONFIGS / f"{name}.toml").learning_rate in (1e-5, 1e-6)


RECIPE_ROWS = ["SCT", "SCT_SFT", "SCT_CPO", "SCT_DPO", "SCT_LCCS", "SCT_Symbol", "Self-Distill", "30B-Distill",
              "Prompt-CoT", "Majority-Vote", "SCT+Critique"]


def test_recipe_list_through_python_m_sct_cli():
    done = subprocess.run([sys.executable, "-m", "sct_cli", "recipe", "list", "--json"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    recipes = {r["name"]: r for r in json.loads(done.stdout)}
    assert list(recipes) == RECIPE_ROWS
    assert [s["kind"] for s in recipes["SCT"]["stages"]] == ["sft", "rl"] and recipes["SCT"]["cot"] == "symbolic"
    assert recipes["SCT_LCCS"]["stages"] == [{"kind": "rl", "objective": "lccs"}]
    assert recipes["SCT_Symbol"]["cot"] == "symbol-only" and recipes["30B-Distill"]["cot_author"] == "teacher"
    assert recipes["Majority-Vote"]["stages"] == [] and recipes["Majority-Vote"]["method"] == "majority-vote"
    assert recipes["SCT+Critique"]["method"] == "tool-critique" and recipes["SCT+Critique"]["stages"] == recipes["SCT"]["stages"]


def test_recipe_and_stage_values_are_checked(sct):
    from sct_sdk.recipes import Recipe, Stage

    with pytest.raises(SctError, match="a stage of kind 'rl' needs an objective out of cpo, goal_fraction, lccs, success, not 'ppo'"):
        Stage("rl", "ppo").trainer(sct)
    with pytest.raises(SctError, match="unknown stage kind 'rlhf' \\(allowed: sft, rl, dpo\\)"):
        Stage("rlhf").trainer(sct)
    with pytest.raises(SctError, match="an sft stage needs training data"):
        Recipe("x", "y", stages=(Stage("sft"),))
    with pytest.raises(SctError, match="cot_author goes with cot='llm' only"):
        Recipe("x", "y", cot="llm", stages=(Stage("sft"),))


def test_an_induced_domain_runs_through_the_whole_pipeline(tmp_path):
    """With domain.induce_model set, the model's domain (here a scripted reply) is induced,
    training problems are random walks from the demonstrated tasks, and the rows carry the
    domain so that rewards and evaluation need no built-in domain."""
    from sct_run.pipeline import Pipeline

    from .test_induce import BLOCKS, ScriptedModel, demonstrations, fenced

    induced = BLOCKS.replace("(domain blocksworld)", "(domain induced-blocks)")

    class Plugin:
        @hookimpl
        def sct_register_models(self, register):
            register(ScriptedModel(fenced(induced), name="scripted/induce"))

    demos = tmp_path / "demos.json"
    demos.write_text(json.dumps(demonstrations()))
    overrides = {"domain": {"induce_model": "scripted/induce", "demos": str(demos)}}
    for value in TOY:
        overrides = merge(overrides, parse_overrides((value,)))
    overrides = merge(overrides, {"data": {"n": 12, "max_length": 4, "held_out": 0.2, "extra": []}, "rl": {"max_steps": 1}, "eval": {"n": 2, "suites": []}})
    sct = Sct(create_plugin_manager(plugins=[Plugin()]))
    report = Pipeline(sct, load_run_config(None, overrides), tmp_path / "out").run()
    assert report["domain"]["source"] == "induced" and report["domain"]["name"] == "induced-blocks"
    assert len(report["domain"]["seeds"]) == 3  # two demonstrations and the extra problem
    rows = [json.loads(line) for line in (tmp_path / "out" / "data" / "train.jsonl").read_text().splitlines()]
    assert len(rows) == 12 and {r["domain"] for r in rows} == {"induced-blocks"}
    assert all("(domain induced-blocks)" in r["domain_pddl"] for r in rows)
    assert [r["overall"]["n"] for r in report["results"]] == [2, 2, 2]
    assert json.loads((tmp_path / "out" / "domain" / "induction.json").read_text())["status"] == "success"


def test_distillation_recipes_choose_who_writes_the_cot(tmp_path):
    from sct_run.pipeline import Pipeline

    sct = Sct()
    teacher = Pipeline(sct, load_run_config(None, {"recipe": "30B-Distill", "teacher": "ollama/qwen3:30b",
                                                   "data": {"cot": "llm"}}), tmp_path / "a")
    assert (teacher.arms[0].cot, teacher.cot_author(teacher.arms[0])) == ("llm", "ollama/qwen3:30b")
    itself = Pipeline(sct, load_run_config(None, {"recipe": "Self-Distill", "base_model": {"path": "/models/qwen3-4b"},
                                                  "data": {"cot": "llm"}}), tmp_path / "b")
    assert (itself.arms[0].cot, itself.cot_author(itself.arms[0])) == ("llm", "/models/qwen3-4b")
    plain = Pipeline(sct, load_run_config(None), tmp_path / "c")
    assert (plain.arms[0].cot, plain.cot_author(plain.arms[0])) == ("none", None)
    with pytest.raises(ConfigError, match="data.cot = 'llm' needs a model to write the CoT: set teacher"):
        Pipeline(sct, load_run_config(None, {"data": {"cot": "llm"}}), tmp_path / "d")


def test_the_paper_mix_as_training_data(tmp_path):
    from sct_eval import load_tasks
    from sct_run.pipeline import Pipeline

    sct = Sct()
    pipeline = Pipeline(sct, load_run_config(None, {"data": {"mix": "paper", "n": 30, "workers": 1}}), tmp_path)
    data = pipeline._data(pipeline._domain(), "none", single=True)
    assert (data.train, data.cot) == (30, "none")
    # 30 = 16 hard + 10 reorder + 4 align (largest remainder); held out at each entry's own ratio
    assert data.held_out == round(16 * 340 / 3048) + round(10 * 227 / 2038) + round(4 * 80 / 719) == 3
    suites = [t.suite for t in load_tasks(sct, data.folder)]
    assert sorted(suites) == ["hard", "hard", "reorder"]


def test_extra_training_problems_join_the_training_split_only(tmp_path):
    from sct_run.pipeline import Pipeline
    from sct_train import load_rows

    sct = Sct()
    config = load_run_config(None, {"data": {"n": 30, "held_out": 0.2, "workers": 1,
                                             "extra": [{"suite": "bw-small-gather", "n": 12}]},
                                    "eval": {"n": 5}})
    pipeline = Pipeline(sct, config, tmp_path)
    data = pipeline._data(pipeline._domain(), "none", single=True)
    assert (data.train, data.held_out) == (42, 8)
    train, held = load_rows(data.folder, "train"), load_rows(data.folder, "held_out")
    assert [r["family"] for r in train].count("gather") == 12 and {r["suite"] for r in held} == {"blocksworld"}
    assert {r["family"] for r in held} <= {"stack", "unstack", "reorder"}
    assert not {r["problem_pddl"].split("(:objects")[1] for r in held} & {r["problem_pddl"].split("(:objects")[1] for r in train}


def test_an_inference_baseline_recipe_trains_nothing(tmp_path):
    result = CliRunner().invoke(cli, toy_args(tmp_path / "cot", "eval.n=2") + ["--recipe", "Prompt-CoT"])
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "cot" / "report.json").read_text())
    assert [m["label"] for m in report["models"]] == ["base"] and report["recipe"]["stages"] == []
    assert [(r["label"], r["method"]) for r in report["results"]] == [("base", "prompt-cot")]
    assert not (tmp_path / "cot" / "models" / "1-sft").exists()
    assert "none (inference baseline)" in (tmp_path / "cot" / "report.md").read_text()

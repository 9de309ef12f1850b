"""sct_train: SFT, constrained RL (GRPO + dual ascent), DPO, LoRA, resuming after a kill, the CLI.

A tiny Llama model (built from scratch, BPE tokenizer) trains for a few steps on a small
plan-only Blocksworld build; assertions are about what the trainers write and compute.
"""

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("trl")

from click.testing import CliRunner  # noqa: E402

from sct_cli.main import cli  # noqa: E402
from sct_sdk import Sct  # noqa: E402
from sct_sdk.errors import ConfigError, SctError  # noqa: E402
from sct_train.dual import DualAscent  # noqa: E402
from sct_train.dpo import PAIRS, _pair, train_dpo  # noqa: E402
from sct_train.rl import DUAL_LOG, train_rl  # noqa: E402
from sct_train.rows import answer_text, load_rows, prompt_messages, sft_dataset  # noqa: E402
from sct_train.settings import DPOSettings, LoraSettings, RLSettings, SamplingSettings, SFTSettings  # noqa: E402
from sct_train.sft import sft_trainer, train_sft  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def small(cls, base_model, plan_data, out, **fields):
    values = {"model": base_model, "data": str(plan_data), "output_dir": str(out), "max_steps": 2,
              "learning_rate": 1e-3, "save_steps": 1, "logging_steps": 1, **fields}
    return cls(**values)


@pytest.fixture(scope="session")
def sft_run(base_model, plan_data, tmp_path_factory):
    settings = small(SFTSettings, base_model, plan_data, tmp_path_factory.mktemp("sft") / "sft", max_steps=3,
                     per_device_batch_size=4, gradient_accumulation_steps=1)
    return settings, train_sft(settings)


def _weights(path):
    from safetensors.torch import load_file

    return load_file(str(Path(path) / "model.safetensors"))


def test_rows_become_prompt_completion_pairs(plan_data):
    rows = load_rows(plan_data, limit=3)
    dataset = sft_dataset(rows)
    assert len(dataset) == 3
    assert [m["role"] for m in dataset[0]["prompt"]] == ["system", "user"]
    assert dataset[0]["completion"] == [{"role": "assistant", "content": answer_text(rows[0])}]
    assert answer_text(rows[0]).startswith("<FINAL>") and answer_text(rows[0]).endswith("</FINAL>")


def test_length_grouped_batches_are_similar_in_length_and_come_in_random_order():
    from sct_train.sft import LengthGroupedBatches

    lengths = [random_length % 97 + 3 for random_length in range(0, 4000, 7)]  # 572 examples
    sampler = LengthGroupedBatches(lengths, batch_size=4, seed=0, chunk=10)
    order = list(sampler)
    assert sorted(order) == list(range(len(lengths)))  # every example once an epoch
    batches = [order[i:i + 4] for i in range(0, len(order), 4)]
    spreads = [max(lengths[i] for i in b) - min(lengths[i] for i in b) for b in batches]
    assert sum(spreads) / len(spreads) < 12  # shuffled examples: ~58 (lengths 3-99)
    widths = [max(lengths[i] for i in b) for b in batches]
    descents = sum(a > b for a, b in zip(widths, widths[1:]))
    assert len(widths) / 4 < descents < 3 * len(widths) / 4  # not long-to-short sweeps
    assert list(LengthGroupedBatches(lengths, 4, seed=0, chunk=10)) == order  # a resumed run sees the same
    sampler.set_epoch(1)
    assert list(sampler) != order and sorted(sampler) == list(range(len(lengths)))
    uneven = list(LengthGroupedBatches(lengths[:570], batch_size=4, seed=0, chunk=10))  # one batch of 2
    cut = [uneven[i:i + 4] for i in range(0, 570, 4)]
    assert all(max(lengths[i] for i in b) - min(lengths[i] for i in b) <= max(spreads) for b in cut)
    assert len(cut[-1]) == 2


def test_offset_and_limit_pick_a_window_of_rows(plan_data):
    every = load_rows(plan_data)
    assert load_rows(plan_data, offset=2, limit=3) == every[2:5]
    assert load_rows(plan_data, offset=len(every) - 1) == every[-1:]
    with pytest.raises(SctError, match=f"offset {len(every)} leaves no rows \\(there are {len(every)}\\)"):
        load_rows(plan_data, offset=len(every))
    with pytest.raises(ConfigError, match="offset"):
        SFTSettings(model="m", data="d", output_dir="o", offset=-1)


def test_load_rows_errors(tmp_path, plan_data):
    with pytest.raises(SctError, match="no held_out2.jsonl or held_out2.parquet there"):
        load_rows(plan_data, "held_out2")
    with pytest.raises(SctError, match="no such dataset folder or file"):
        load_rows(tmp_path / "nothing.jsonl")
    bad = tmp_path / "bad.jsonl"
    bad.write_text(json.dumps({"messages": [{"role": "user", "content": "x"}]}) + "\n")
    with pytest.raises(SctError, match="row 1 needs 'messages' ending in an assistant turn"):
        load_rows(bad)
    assert len(load_rows(plan_data / "train.parquet")) == len(load_rows(plan_data / "train.jsonl"))


def test_sft_loss_is_on_the_assistant_turn_only(base_model, plan_data, tmp_path):
    trainer, rows = sft_trainer(small(SFTSettings, base_model, plan_data, tmp_path / "sft"))
    example = trainer.train_dataset[0]
    tokenizer = trainer.processing_class
    learned = [t for t, label in zip(example["input_ids"], example["labels"]) if label != -100]
    answer = tokenizer(answer_text(rows[0]), add_special_tokens=False)["input_ids"]
    # the answer's tokens and the end-of-turn marker: nothing of the system or user turn
    assert learned[:len(answer)] == answer
    assert len(learned) - len(answer) <= 3
    assert len(example["input_ids"]) > 5 * len(learned)


def test_sft_writes_a_trained_model_and_its_summary(sft_run, base_model):
    settings, summary = sft_run
    out = Path(settings.output_dir)
    assert summary.model == str(out / "final") and summary.global_step == 3
    assert summary.prompt_style == load_rows(settings.data)[0]["prompt_style"] == "paper"
    assert json.loads((out / "train.json").read_text())["global_step"] == 3
    before, after = _weights(base_model), _weights(out / "final")
    assert before.keys() == after.keys()
    assert any(not torch.equal(before[k], after[k]) for k in before)
    assert summary.throughput["tokens"] > 0 and summary.throughput["tokens_per_second"] > 0
    assert [e["step"] for e in summary.log if "loss" in e] == [1, 2, 3]
    # a finished stage is not repeated
    assert train_sft(settings) == summary
    from transformers import AutoModelForCausalLM, AutoTokenizer

    model = AutoModelForCausalLM.from_pretrained(out / "final")
    assert model.config.num_hidden_layers == 1 and AutoTokenizer.from_pretrained(out / "final").chat_template


def test_sft_with_lora_saves_the_adapter_and_a_merged_model(base_model, plan_data, tmp_path):
    settings = small(SFTSettings, base_model, plan_data, tmp_path / "lora", lora=LoraSettings(r=4, alpha=8))
    summary = train_sft(settings)
    assert (tmp_path / "lora" / "adapter" / "adapter_config.json").is_file()
    merged = _weights(summary.model)
    assert merged.keys() == _weights(base_model).keys()  # a plain model: no lora_A / lora_B tensors


#: a listener that kills the process when a progress event reports step N
KILLER = """
import os, signal, sys
from sct_sdk import Sct, create_plugin_manager, hookimpl
class Kill:
    @hookimpl
    def sct_on_event(self, event):
        if event.kind == "advance" and event.current == STEP:
            os.kill(os.getpid(), signal.SIGKILL)
sct = Sct(create_plugin_manager(plugins=[Kill()]))
"""

KILL_AT_STEP_3 = KILLER.replace("STEP", "3") + """
from sct_train.settings import SFTSettings
from sct_train.sft import train_sft
train_sft(SFTSettings(model=sys.argv[1], data=sys.argv[2], output_dir=sys.argv[3], max_steps=5, save_steps=2,
                      logging_steps=1, learning_rate=1e-3), sct.progress("sft"))
"""


@pytest.mark.slow  # SFT in a child process killed at step 3, then resumed (about 14 s of CPU)
def test_sft_killed_mid_run_resumes_from_its_checkpoint(base_model, plan_data, tmp_path):
    out = tmp_path / "killed"
    done = subprocess.run([sys.executable, "-c", KILL_AT_STEP_3, base_model, str(plan_data), str(out)],
                          capture_output=True, text=True)
    assert done.returncode == -9, done.stderr[-2000:]
    assert (out / "checkpoint-2" / "trainer_state.json").is_file() and not (out / "train.json").exists()
    summary = train_sft(SFTSettings(model=base_model, data=str(plan_data), output_dir=str(out), max_steps=5,
                                    save_steps=2, logging_steps=1, learning_rate=1e-3))
    assert summary.resumed_from == "checkpoint-2" and summary.global_step == 5
    assert summary.throughput["steps"] == 3
    assert [e["step"] for e in summary.log if "loss" in e] == [1, 2, 3, 4, 5]


def test_dual_ascent_follows_the_measured_cost(tmp_path):
    dual = DualAscent(tmp_path / "dual.jsonl", cost_limit=0.25, multiplier_init=1.0, multiplier_lr=0.1)
    reward, cost = dual.wrap(lambda p, c, **k: [0.5] * len(c), lambda p, c, **k: [float(len(x)) for x in c])
    assert [f.__name__ for f in (reward, cost)] == ["goal_fraction_reward", "constraint_cost"]
    assert dual.step(1) is None  # nothing measured yet
    reward(None, ["a", "bb"]), cost(None, ["a", "bb"])  # mean cost 1.5
    entry = dual.step(1)
    assert entry == {"step": 1, "cost": 1.5, "reward": 0.5, "multiplier": pytest.approx(1.125)}
    cost(None, ["", ""])  # cost 0 < d: the multiplier falls, never below 0
    for step in range(2, 60):
        cost(None, ["", ""])
        dual.step(step)
    assert dual.multiplier == 0.0 and dual.reward_weights() == [1.0, -0.0]
    again = DualAscent(tmp_path / "dual.jsonl", 0.25, 1.0, 0.1)
    again.resume(1)
    assert again.multiplier == pytest.approx(1.125)
    assert len((tmp_path / "dual.jsonl").read_text().splitlines()) == 1


def test_cpo_logs_reward_cost_multiplier_and_kl(sct, sft_run, plan_data, tmp_path):
    _, sft = sft_run
    settings = small(RLSettings, sft.model, plan_data, tmp_path / "rl", learning_rate=1e-4, multiplier_lr=0.1,
                     sampling=SamplingSettings(max_new_tokens=24))
    summary = train_rl(settings, sct)
    steps = [json.loads(line) for line in (tmp_path / "rl" / DUAL_LOG).read_text().splitlines()]
    assert [s["step"] for s in steps] == [1, 2]
    multiplier = 1.0
    for s in steps:  # mu <- max(0, mu + eta (C - d)), from the cost each step measured
        multiplier = max(0.0, multiplier + 0.1 * (s["cost"] - 0.25))
        assert s["multiplier"] == pytest.approx(multiplier)
    logged = [e for e in summary.log if "loss" in e]
    assert len(logged) == 2
    for entry, s in zip(logged, steps):
        assert entry["cpo/multiplier"] == pytest.approx(s["multiplier"]) and entry["cpo/cost_limit"] == 0.25
        assert entry["cpo/cost"] == pytest.approx(s["cost"])
        assert entry["rewards/constraint_cost/mean"] == pytest.approx(s["cost"])
        assert "kl" in entry and "rewards/goal_fraction_reward/mean" in entry
    assert summary.extra["objective"] == "cpo" and Path(summary.model, "config.json").is_file()
    assert summary.dual_log == str(tmp_path / "rl" / DUAL_LOG)
    assert json.loads((tmp_path / "rl" / "train.json").read_text())["dual_log"] == summary.dual_log


@pytest.mark.parametrize("objective", ["lccs", "goal_fraction"])
def test_an_objective_other_than_cpo_uses_its_reward_alone(sct, sft_run, plan_data, tmp_path, objective):
    _, sft = sft_run
    settings = small(RLSettings, sft.model, plan_data, tmp_path / objective, objective=objective, max_steps=1,
                     sampling=SamplingSettings(max_new_tokens=16))
    summary = train_rl(settings, sct)
    logged = [e for e in summary.log if "loss" in e]
    rewards = {key for key in logged[0] if key.startswith("rewards/") and key.endswith("/mean")}
    assert rewards == {f"rewards/{objective}_reward/mean"} and "cpo/multiplier" not in logged[0]
    assert not (tmp_path / objective / DUAL_LOG).exists() and summary.dual_log is None
    assert summary.extra["objective"] == objective


def test_dpo_pairs_a_validated_with_a_failed_sample(sct, plan_data):
    from sct_rewards import DomainRewards

    rewards = DomainRewards(sct)
    row = load_rows(plan_data, limit=1)[0]
    good, bad, worse = answer_text(row), "<FINAL>[[stack, b1, b1, r0]]</FINAL>", "no plan"
    record = _pair(rewards, row, [bad, good, worse])
    assert record["succeeded"] == 1
    assert record["pair"]["chosen"] == good and record["pair"]["chosen_from"] == "sample"
    assert record["pair"]["rejected"] in (bad, worse)
    only_failures = _pair(rewards, row, [bad, bad])
    assert only_failures["pair"] == {"chosen": good, "rejected": bad, "chosen_from": "reference"}
    assert _pair(rewards, row, [good, good]) == {"samples": 2, "succeeded": 2, "pair": None}


def test_dpo_mines_pairs_once_and_trains(sct, sft_run, plan_data, tmp_path):
    _, sft = sft_run
    settings = small(DPOSettings, sft.model, plan_data, tmp_path / "dpo", limit=3, max_steps=1,
                     samples_per_prompt=2, per_device_batch_size=2, gradient_accumulation_steps=1,
                     sampling=SamplingSettings(max_new_tokens=24))
    summary = train_dpo(settings, sct)
    records = [json.loads(line) for line in (tmp_path / "dpo" / PAIRS).read_text().splitlines()]
    assert len(records) == 3 and {r["samples"] for r in records} == {2}
    assert summary.extra["pairs"] == sum(r["pair"] is not None for r in records) > 0
    assert "rewards/margins" in [e for e in summary.log if "loss" in e][0]
    # mining resumes from pairs.jsonl: a second run of a changed training adds no records
    (tmp_path / "dpo" / "train.json").unlink()
    train_dpo(replace(settings, max_steps=2), sct)
    assert len((tmp_path / "dpo" / PAIRS).read_text().splitlines()) == 3


def test_prompt_messages_stop_before_the_answer(plan_data):
    row = load_rows(plan_data, limit=1)[0]
    assert prompt_messages(row) == row["messages"][:2]


def test_cli_train_sft_with_overrides_and_errors(base_model, plan_data, tmp_path):
    config = tmp_path / "sft.toml"
    config.write_text(f'model = "{base_model}"\ndata = "{plan_data}"\noutput_dir = "{tmp_path / "cli"}"\n'
                      'learning_rate = 1e-3\nlogging_steps = 1\n')
    runner = CliRunner()
    result = runner.invoke(cli, ["train", "sft", "--config", str(config), "--set", "max_steps=1", "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert summary["global_step"] == 1 and summary["settings"]["max_steps"] == 1
    bad = runner.invoke(cli, ["train", "rl", "--config", str(config), "--set", "objective=ppo"])
    assert bad.exit_code == 2
    assert bad.stderr.strip() == (f"error: {config}: config field 'objective': 'ppo' is not allowed "
                                  "(allowed: cpo, goal_fraction, lccs, success)")
    typo = runner.invoke(cli, ["train", "sft", "--config", str(config), "--set", "sampling.top_p=2"])
    assert typo.exit_code == 2 and "config field 'sampling': unknown field" in typo.stderr
    assert "Traceback" not in bad.output + typo.output


def test_precision_follows_the_devices(base_model, plan_data, tmp_path, monkeypatch):
    from sct_train.runtime import precision_args

    monkeypatch.setattr(torch.cuda, "is_available", lambda: False)
    assert precision_args("auto") == {"use_cpu": True, "bf16": False, "fp16": False}
    with pytest.raises(SctError, match="precision 'bf16' needs a GPU; use 'auto' or 'fp32' on CPU"):
        train_sft(small(SFTSettings, base_model, plan_data, tmp_path / "bf16", precision="bf16"))
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "is_bf16_supported", lambda: True)
    assert precision_args("auto") == {"use_cpu": False, "bf16": True, "fp16": False}
    assert precision_args("fp16") == {"use_cpu": False, "bf16": False, "fp16": True}


def test_reward_columns_are_required_for_rl(base_model, tmp_path):
    rows = tmp_path / "rows.jsonl"
    rows.write_text(json.dumps({"messages": [{"role": "user", "content": "x"},
                                             {"role": "assistant", "content": "y"}]}) + "\n")
    with pytest.raises(SctError, match="the RL data needs the columns domain, problem_pddl, plan"):
        train_rl(RLSettings(model=base_model, data=str(rows), output_dir=str(tmp_path / "rl")), Sct())


KILL_RL_AT_STEP_2 = KILLER.replace("STEP", "2") + """
from sct_train.settings import RLSettings, SamplingSettings
from sct_train.rl import train_rl
train_rl(RLSettings(model=sys.argv[1], data=sys.argv[2], output_dir=sys.argv[3], max_steps=3, save_steps=1,
                    logging_steps=1, learning_rate=1e-4, multiplier_lr=0.1,
                    sampling=SamplingSettings(max_new_tokens=16)), sct, sct.progress("rl"))
"""


@pytest.mark.slow  # CPO in a child process killed at step 2, then resumed (about 12 s of CPU)
def test_cpo_killed_mid_run_resumes_with_its_multiplier(sct, sft_run, plan_data, tmp_path):
    _, sft = sft_run
    out = tmp_path / "rl-killed"
    done = subprocess.run([sys.executable, "-c", KILL_RL_AT_STEP_2, sft.model, str(plan_data), str(out)],
                          capture_output=True, text=True)
    assert done.returncode == -9, done.stderr[-2000:]
    before = [json.loads(line) for line in (out / DUAL_LOG).read_text().splitlines()]
    assert [e["step"] for e in before] == [1, 2]  # step 2 was logged, its checkpoint never written
    assert not (out / "checkpoint-2").exists()
    summary = train_rl(RLSettings(model=sft.model, data=str(plan_data), output_dir=str(out), max_steps=3,
                                  save_steps=1, logging_steps=1, learning_rate=1e-4, multiplier_lr=0.1,
                                  sampling=SamplingSettings(max_new_tokens=16)), sct)
    assert summary.resumed_from == "checkpoint-1" and summary.global_step == 3
    after = [json.loads(line) for line in (out / DUAL_LOG).read_text().splitlines()]
    assert [e["step"] for e in after] == [1, 2, 3] and after[0] == before[0]
    multiplier = before[0]["multiplier"]  # the resumed run continues from step 1's multiplier
    for entry in after[1:]:
        multiplier = max(0.0, multiplier + 0.1 * (entry["cost"] - 0.25))
        assert entry["multiplier"] == pytest.approx(multiplier)


def test_an_rl_step_trains_on_its_own_instances_rewards_and_never_the_process_wide_one(
        sft_run, plan_data, tmp_path, monkeypatch):
    import sct_sdk
    import sct_sdk.host
    from sct_sdk import create_plugin_manager, hookimpl

    scored = []

    def brevity_reward(prompts, completions, **kwargs):
        scored.append(len(completions))
        return [-len(str(c)) / 100 for c in completions]

    class Brevity:
        @hookimpl
        def sct_register_reward_functions(self, register):
            register(brevity_reward)

    def refuse():
        raise AssertionError("the process-wide Sct was asked for")

    monkeypatch.setattr(sct_sdk.host, "_default", None)
    monkeypatch.setattr(sct_sdk.host, "default_sct", refuse)
    monkeypatch.setattr(sct_sdk, "default_sct", refuse)
    sct = Sct(create_plugin_manager(plugins=[Brevity()]))  # the installed plugins and one reward more
    _, sft = sft_run
    settings = small(RLSettings, sft.model, plan_data, tmp_path / "rl", objective="brevity", max_steps=1,
                     sampling=SamplingSettings(max_new_tokens=8))
    summary = train_rl(settings, sct)
    assert scored and summary.global_step == 1
    assert "rewards/brevity_reward/mean" in [e for e in summary.log if "loss" in e][0]
    assert sct_sdk.host._default is None

"""Config files (sct_sdk.configs) and the trainers' settings: every bad field is named."""

import json

import pytest

from sct_sdk.configs import from_mapping, load_config, read_config_file, to_mapping
from sct_sdk.errors import ConfigError, SctError
from sct_train.settings import DPOSettings, LoraSettings, RLSettings, SFTSettings

PATHS = {"model": "m", "data": "d", "output_dir": "o"}


def test_paper_defaults():
    sft = SFTSettings(**PATHS)
    assert (sft.epochs, sft.learning_rate, sft.per_device_batch_size, sft.gradient_accumulation_steps) == (5, 1e-5, 2, 2)
    rl = RLSettings(**PATHS)
    assert (rl.learning_rate, rl.beta, rl.cost_limit, rl.cost_weight, rl.epochs, rl.max_grad_norm) == (
        1e-6, 0.1, 0.25, 0.5, 3, 1.0)
    assert (rl.per_device_batch_size * rl.gradient_accumulation_steps, rl.objective) == (4, "cpo")
    assert (rl.sampling.temperature, rl.sampling.top_p, rl.sampling.max_new_tokens) == (0.6, 0.95, 16384)


def test_toml_file_with_nested_tables(tmp_path):
    path = tmp_path / "rl.toml"
    path.write_text('model = "m"\ndata = "d"\noutput_dir = "o"\nobjective = "lccs"\nlearning_rate = 2e-6\n'
                    '[sampling]\ntemperature = 0.8\n[lora]\nr = 8\n')
    rl = load_config(RLSettings, path)
    assert (rl.objective, rl.learning_rate, rl.sampling.temperature, rl.sampling.top_p) == ("lccs", 2e-6, 0.8, 0.95)
    assert rl.lora == LoraSettings(r=8)


def test_json_file_and_round_trip(tmp_path):
    path = tmp_path / "sft.json"
    path.write_text(json.dumps({**PATHS, "epochs": 1, "lora": {"alpha": 8}}))
    sft = load_config(SFTSettings, path)
    assert sft.epochs == 1.0 and isinstance(sft.epochs, float) and sft.lora.alpha == 8
    assert from_mapping(SFTSettings, to_mapping(sft)) == sft


@pytest.mark.parametrize("values, field, message", [
    ({"lr": 1}, "lr", "unknown field (allowed: model, data, output_dir"),
    ({"precision": "fp8"}, "precision", "'fp8' is not allowed (allowed: auto, fp32, bf16, fp16)"),
    ({"learning_rate": "fast"}, "learning_rate", "expected a number, got 'fast'"),
    ({"per_device_batch_size": 1.5}, "per_device_batch_size", "expected an integer, got 1.5"),
    ({"per_device_batch_size": 0}, "per_device_batch_size", "must be at least 1, got 0"),
    ({"gradient_checkpointing": "yes"}, "gradient_checkpointing", "expected true or false, got 'yes'"),
    ({"lora": {"r": 0}}, "lora.r", "must be at least 1, got 0"),
    ({"lora": {"rank": 4}}, "lora.rank", "unknown field (allowed: r, alpha, dropout, target_modules)"),
    ({"lora": 4}, "lora", "expected a table of fields (r, alpha, dropout, target_modules), got 4"),
    ({"epochs": 0}, "epochs", "give epochs > 0 or max_steps > 0"),
])
def test_bad_sft_fields_are_named(values, field, message):
    with pytest.raises(ConfigError) as info:
        from_mapping(SFTSettings, {**PATHS, **values})
    assert info.value.field == field
    assert message in str(info.value)


@pytest.mark.parametrize("cls, values, field, message", [
    (RLSettings, {"num_generations": 3}, "num_generations",
     "3 does not divide the batch of per_device_batch_size x gradient_accumulation_steps = 4"),
    (RLSettings, {"num_generations": 1}, "num_generations", "at least 2 completions per prompt"),
    (RLSettings, {"sampling": {"top_p": 1.5}}, "sampling.top_p", "1.5 is not in (0, 1]"),
    (RLSettings, {"cost_limit": -1}, "cost_limit", "must be >= 0"),
    (DPOSettings, {"samples_per_prompt": 0}, "samples_per_prompt", "must be at least 1"),
    (DPOSettings, {"beta": 0}, "beta", "must be > 0"),
])
def test_bad_rl_and_dpo_fields_are_named(cls, values, field, message):
    with pytest.raises(ConfigError) as info:
        from_mapping(cls, {**PATHS, **values})
    assert info.value.field == field and message in str(info.value)


def test_missing_required_field():
    with pytest.raises(ConfigError, match="config field 'output_dir': missing"):
        from_mapping(SFTSettings, {"model": "m", "data": "d"})


def test_file_errors_say_where(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("model = \n")
    with pytest.raises(SctError, match=r"bad.toml: not valid TOML"):
        read_config_file(bad)
    bad_json = tmp_path / "bad.json"
    bad_json.write_text('{"model": "m",\n  "data": }')
    with pytest.raises(SctError, match=r"bad.json:2:11: not valid JSON"):
        read_config_file(bad_json)
    with pytest.raises(SctError, match=r"a config file is .toml or .json, not '.yaml'"):
        read_config_file(tmp_path / "x.yaml")
    with pytest.raises(SctError, match=r"missing.toml: cannot read file"):
        read_config_file(tmp_path / "missing.toml")
    field = tmp_path / "field.toml"
    field.write_text('model = "m"\ndata = "d"\noutput_dir = "o"\nprecision = "fp8"\n')
    with pytest.raises(SctError, match=r"field.toml: config field 'precision': 'fp8' is not allowed"):
        load_config(SFTSettings, field)

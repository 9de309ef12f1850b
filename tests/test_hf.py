"""The hf plugin (plugins/sct_hf): the tiny-model builder and local models run in-process."""

from __future__ import annotations

import json

import pytest

from sct_hf import ChatRequestError, HFModel, build_tiny_model, train_tokenizer
from sct_hf.local import _choice
from sct_hf.messages import template_messages
from sct_hf.toolcalls import parse_tool_calls
from sct_sdk import Sct, SctError, create_plugin_manager
from sct_sdk.components import LanguageModel

CORPUS = [
    "(on a b) (clear a) (ontable b) (handempty)",
    "<FINAL>[[unstack, a, b], [put-down, a]]</FINAL>",
    "pick-up put-down stack unstack the plan is",
]
USER = [{"role": "user", "content": "unstack a b"}]
TOOL = {"type": "function", "function": {"name": "validate_plan", "description": "Validate a plan.",
                                          "parameters": {"type": "object", "properties": {}}}}


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    return build_tiny_model(tmp_path_factory.mktemp("tiny") / "tiny", CORPUS, hidden_size=32, num_heads=2,
                            max_position_embeddings=64)


@pytest.fixture(scope="module")
def model(model_dir):
    return HFModel(model_dir).load()


def test_builder_writes_a_loadable_model_directory(model_dir):
    from transformers import AutoModelForCausalLM, AutoTokenizer

    assert {"config.json", "model.safetensors", "tokenizer.json", "generation_config.json"} <= {
        p.name for p in model_dir.iterdir()
    }
    tokenizer = AutoTokenizer.from_pretrained(model_dir)
    loaded = AutoModelForCausalLM.from_pretrained(model_dir)
    assert loaded.config.model_type == "llama"
    assert loaded.config.vocab_size == len(tokenizer)
    assert (loaded.config.hidden_size, loaded.config.num_hidden_layers) == (32, 2)


def test_word_tokenizer_has_one_token_per_atom_head_and_argument():
    tokenizer = train_tokenizer(CORPUS, "word")
    pieces = tokenizer.convert_ids_to_tokens(tokenizer("<FINAL>[[unstack, a, b], [put-down, a]]</FINAL>")["input_ids"])
    assert pieces == ["<", "FINAL", ">[[unstack", ", a", ", b", "], [put-down", ", a", "]]</", "FINAL", ">"]
    assert tokenizer.convert_ids_to_tokens(tokenizer("pick-up zebra")["input_ids"]) == ["pick-up", "<unk>"]


def test_word_tokenizer_knows_a_name_after_every_opener_it_saw():
    """``put-down`` only ever follows ``"], ["`` in the corpus, ``unstack`` only ``">[["`` or a space."""
    tokenizer = train_tokenizer(CORPUS, "word")
    pieces = tokenizer.convert_ids_to_tokens(tokenizer("<FINAL>[[put-down, a], [unstack, a, b]]</FINAL>")["input_ids"])
    assert pieces == ["<", "FINAL", ">[[put-down", ", a", "], [unstack", ", a", ", b", "]]</", "FINAL", ">"]
    assert tokenizer.convert_ids_to_tokens(tokenizer("unstack a, put-down")["input_ids"]) == ["unstack", " a", ", put-down"]


@pytest.mark.parametrize("text", [
    "<FINAL>[[unstack, a, b], [put-down, a]]</FINAL>",
    "(on a b)\n(clear a) (ontable b)\n(handempty)",
    "<FINAL>[[unstack, 17, 3, 0], [put-down, 42, 99]]</FINAL>",  # integers below 100 are always known
])
def test_word_tokenizer_decodes_exactly_what_it_encoded(text):
    tokenizer = train_tokenizer(CORPUS, "word")
    ids = tokenizer(text, add_special_tokens=False)["input_ids"]
    assert tokenizer.unk_token_id not in ids
    assert tokenizer.decode(ids) == text


def test_word_tokenizer_round_trips_a_chat_through_a_saved_directory(tmp_path):
    from transformers import AutoTokenizer

    train_tokenizer(CORPUS, "word").save_pretrained(tmp_path)
    tokenizer = AutoTokenizer.from_pretrained(tmp_path)
    answer = "<FINAL>[[unstack, a, b]]</FINAL>"
    ids = tokenizer.apply_chat_template([*USER, {"role": "assistant", "content": answer}], tokenize=False)
    encoded = tokenizer(ids, add_special_tokens=False)["input_ids"]
    assert tokenizer.decode(encoded, skip_special_tokens=True) == "\nunstack a b\n\n" + answer + "\n"


def test_bpe_tokenizer_round_trips_any_text():
    tokenizer = train_tokenizer(CORPUS, "bpe", vocab_size=300)
    text = "Zürich (on x y)\n\t{json: 1}"
    assert tokenizer.decode(tokenizer(text)["input_ids"]) == text


def test_chat_template_renders_roles_tools_and_tool_calls(model):
    assert model.prompt(USER) == "<|user|>\nunstack a b</s>\n<|assistant|>\n"
    call = {"id": "c1", "type": "function", "function": {"name": "validate_plan", "arguments": '{"plan": "x"}'}}
    history = [*USER, {"role": "assistant", "content": None, "tool_calls": [call]},
               {"role": "tool", "tool_call_id": "c1", "content": "valid"}]
    prompt = model.prompt(history, tools=[TOOL])
    assert prompt.startswith("<|system|>\nTools you may call")
    assert json.dumps(TOOL) in prompt
    assert '<|assistant|>\n<tool_call>{"name": "validate_plan", "arguments": {"plan": "x"}}</tool_call></s>' in prompt
    assert prompt.endswith("<|tool|>\nvalid</s>\n<|assistant|>\n")


def test_chat_returns_an_openai_completion_with_usage(model):
    from transformers import AutoTokenizer

    assert isinstance(model, LanguageModel)
    response = model.chat(USER, max_tokens=6, temperature=0)
    tokenizer = AutoTokenizer.from_pretrained(model.path)
    prompt_ids = tokenizer(model.prompt(USER), add_special_tokens=False)["input_ids"]
    assert response["usage"]["prompt_tokens"] == response.usage.prompt_tokens == len(prompt_ids)
    assert 1 <= response.usage.completion_tokens <= 6
    assert response.usage.total_tokens == response.usage.prompt_tokens + response.usage.completion_tokens
    choice = response.choices[0]
    assert choice.message.role == "assistant" and isinstance(choice.message.content, str)
    assert choice.finish_reason in ("stop", "length")
    assert (response.object, response.model) == ("chat.completion", model.path.name)
    assert model.chat(USER, max_tokens=6, temperature=0).choices[0].message == choice.message  # greedy


def test_sampling_with_a_seed_is_reproducible_and_n_gives_n_choices(model):
    first = model.chat(USER, max_tokens=8, temperature=1.0, n=3, seed=7)
    again = model.chat(USER, max_tokens=8, temperature=1.0, n=3, seed=7)
    assert [c.index for c in first.choices] == [0, 1, 2]
    assert [c.message.content for c in first.choices] == [c.message.content for c in again.choices]
    assert first.usage.completion_tokens <= 3 * 8


def test_bad_requests_are_refused_with_the_reason(model):
    with pytest.raises(ChatRequestError, match="^max_tokens: input should be greater than or equal to 1, got 0$"):
        model.chat(USER, max_tokens=0)
    with pytest.raises(ChatRequestError, match="more than the model's context of 64 tokens"):
        model.chat(USER, max_tokens=100)
    assert model.chat(USER).usage.completion_tokens <= 64 - 6  # the default length fits the context
    with pytest.raises(ChatRequestError, match="messages must not be empty"):
        model.chat([])


def test_generated_tool_call_blocks_become_tool_calls(model):
    tokenizer = train_tokenizer([*CORPUS, '<tool_call>{"name": "validate_plan"}</tool_call>'], "bpe", 400)
    text = 'Checking.<tool_call>{"name": "validate_plan", "arguments": {"plan": "(stack a b)"}}</tool_call>'
    ids = tokenizer(text)["input_ids"] + [tokenizer.eos_token_id]
    choice, used = _choice(tokenizer, 0, ids, [], parse_tools=True)
    assert used == len(ids) and choice["finish_reason"] == "tool_calls"
    assert choice["message"]["content"] == "Checking."
    (call,) = choice["message"]["tool_calls"]
    assert call["function"] == {"name": "validate_plan", "arguments": '{"plan": "(stack a b)"}'}
    plain, _ = _choice(tokenizer, 0, ids, [], parse_tools=False)
    assert plain["finish_reason"] == "stop" and plain["message"]["content"] == text


def test_stop_strings_cut_the_reply():
    tokenizer = train_tokenizer(CORPUS, "bpe", 300)
    choice, _ = _choice(tokenizer, 0, tokenizer("the plan is (on a b)")["input_ids"], [" (on"], False)
    assert (choice["message"]["content"], choice["finish_reason"]) == ("the plan is", "stop")


def test_parse_tool_calls_keeps_malformed_blocks_as_text():
    content, calls = parse_tool_calls('<tool_call>{"name": "f", "arguments": {"x": 1}}</tool_call>'
                                      '<tool_call>not json</tool_call>')
    assert [c["function"] for c in calls] == [{"name": "f", "arguments": '{"x": 1}'}]
    assert content == "<tool_call>not json</tool_call>"


def test_malformed_messages_are_refused_with_their_index(model):
    with pytest.raises(ChatRequestError, match=r"^messages\[1\] needs a 'role', one of system, developer, "):
        model.chat([*USER, {"content": "no role"}])
    with pytest.raises(ChatRequestError, match=r"^messages\[0\]: only text content parts are supported$"):
        model.chat([{"role": "user", "content": [{"type": "image_url", "image_url": {"url": "x"}}]}])
    parts = [{"role": "user", "content": [{"type": "text", "text": "unstack "}, {"type": "text", "text": "a b"}]}]
    assert model.prompt(parts) == model.prompt(USER)


def test_template_messages_turns_json_arguments_into_dicts():
    call = {"id": "c", "type": "function", "function": {"name": "f", "arguments": '{"x": 1}'}}
    (converted,) = template_messages([{"role": "assistant", "content": None, "tool_calls": [call]}])
    assert converted["tool_calls"][0]["function"]["arguments"] == {"x": 1}
    assert call["function"]["arguments"] == '{"x": 1}'  # the caller's message is untouched


def hf_only() -> Sct:
    import sct_hf.plugin

    return Sct(create_plugin_manager(load_entrypoints=False, plugins=[sct_hf.plugin]))


def test_sct_model_resolves_directories_and_hf_prefix(model_dir, tmp_path):
    by_path = hf_only().model(str(model_dir))
    assert isinstance(by_path, HFModel) and by_path.path == model_dir
    assert hf_only().model(f"hf:{model_dir}").check() == {"path": str(model_dir), "model_type": "llama",
                                                           "name": "tiny"}
    with pytest.raises(SctError, match=f"^model 'hf:{tmp_path}/missing': no such directory {tmp_path}/missing$"):
        hf_only().model(f"hf:{tmp_path}/missing")
    with pytest.raises(SctError, match="not a Hugging Face model directory"):
        hf_only().model(f"hf:{tmp_path}")
    with pytest.raises(SctError, match="no plugin resolves the model 'openai/gpt-4o'"):
        hf_only().model("openai/gpt-4o")  # left to the litellm plugin


def test_a_padded_batch_gives_what_one_by_one_gives(model):
    conversations = [USER, [{"role": "user", "content": "(on a b) (clear a) (ontable b) plan"}],
                     [{"role": "system", "content": "stack"}, {"role": "user", "content": "a"}]]
    batched = model.chat_batch(conversations, max_tokens=6, temperature=0, n=2)
    single = [model.chat(c, max_tokens=6, temperature=0, n=2) for c in conversations]
    assert [r.usage for r in batched] == [r.usage for r in single]
    assert [[c.message for c in r.choices] for r in batched] == [[c.message for c in r.choices] for r in single]
    assert len({r.usage.prompt_tokens for r in batched}) == 3  # the rows were padded


def test_a_tokenizer_without_pad_token_still_batches(model_dir, tmp_path):
    import shutil

    copy = shutil.copytree(model_dir, tmp_path / "nopad")
    config_file = copy / "tokenizer_config.json"
    config = json.loads(config_file.read_text())
    del config["pad_token"]
    config_file.write_text(json.dumps(config))
    from transformers import AutoTokenizer

    assert AutoTokenizer.from_pretrained(copy).pad_token is None
    model = HFModel(copy).load()
    replies = model.chat_batch([USER, [{"role": "user", "content": "(on a b) plan"}]], max_tokens=3, temperature=0)
    assert [r.usage.prompt_tokens for r in replies] == [9, 12]  # the chat template's newlines are tokens too

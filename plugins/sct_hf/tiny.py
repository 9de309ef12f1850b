"""Build a small Hugging Face causal LM from scratch: a Llama config and a tokenizer trained on text.

No weights are downloaded.  The result is an ordinary ``save_pretrained`` model directory
(config, safetensors weights, tokenizer with a chat template) that loads through the same
``AutoModelForCausalLM`` / ``AutoTokenizer`` path as a hub model.  Tests, the local server and
training code all start from it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable, Literal

#: role markers and control tokens; each is one token in every tokenizer built here.
PAD, UNK, BOS, EOS = "<pad>", "<unk>", "<s>", "</s>"
ROLE_TOKENS = ("<|system|>", "<|user|>", "<|assistant|>", "<|tool|>")
SPECIAL_TOKENS = (PAD, UNK, BOS, EOS, *ROLE_TOKENS)

#: a chat template in the common "role marker, content, end-of-turn" shape; tools are listed in a
#: system turn and tool calls written as Hermes-style ``<tool_call>`` blocks (what sct_hf parses).
#: A call's arguments are written as the JSON object they are, whether a message holds them as
#: JSON text (OpenAI's form, the training rows') or as a mapping (what ``template_messages``
#: hands templates), so a model sees its calls in the form it learned to write them.
#: An assistant turn's text and its end are marked ``{% generation %}`` (for a loss on the
#: assistant's tokens only, as trl's ``assistant_only_loss`` takes it: not on tool results).
TOOLS_PREAMBLE = 'Tools you may call, one <tool_call>{"name": ..., "arguments": {...}}</tool_call> each:'
CHAT_TEMPLATE = (
    "{% if tools %}{{ '<|system|>\\n" + TOOLS_PREAMBLE + "\\n' }}{% for tool in tools %}{{ tool | tojson }}{{ '\\n' }}{% endfor %}"
    "{{ '</s>\\n' }}{% endif %}"
    "{% for message in messages %}"
    "{{ '<|' + message['role'] + '|>\\n' }}"
    "{% if message['role'] == 'assistant' %}{% generation %}"
    "{{ message['content'] or '' }}"
    "{% for call in message.get('tool_calls') or [] %}"
    "{% set arguments = call['function']['arguments'] %}"
    "{{ '<tool_call>{\"name\": ' + call['function']['name'] | tojson + ', \"arguments\": ' }}"
    "{{ arguments if arguments is string else arguments | tojson }}{{ '}</tool_call>' }}"
    "{% endfor %}"
    "{{ '</s>' }}{% endgeneration %}{{ '\\n' }}"
    "{% else %}{{ (message['content'] or '') + '</s>\\n' }}{% endif %}"
    "{% endfor %}"
    "{% if add_generation_prompt %}{{ '<|assistant|>\\n' }}{% endif %}"
)


def tool_call_block(call: dict) -> str:
    """An OpenAI-style tool call as ``CHAT_TEMPLATE`` writes it (the Hermes ``<tool_call>`` block)."""
    function, arguments = call["function"], call["function"]["arguments"]
    written = arguments if isinstance(arguments, str) else json.dumps(arguments, ensure_ascii=False)
    return f'<tool_call>{{"name": {json.dumps(function["name"], ensure_ascii=False)}, "arguments": {written}}}</tool_call>'


def conversation_texts(messages: Iterable[dict], tools: Iterable[dict] | None = None) -> list[str]:
    """What ``CHAT_TEMPLATE`` writes for a conversation besides its markers: each message's text, each
    tool call's block and, with ``tools``, the tools' turn; what a tokenizer for such
    conversations is trained on (for plain chats: the messages' texts)."""
    messages = list(messages)
    texts = [m.get("content") or "" for m in messages]
    texts += [tool_call_block(call) for m in messages for call in m.get("tool_calls") or []]
    if tools:
        texts += [TOOLS_PREAMBLE, *(json.dumps(tool, ensure_ascii=False) for tool in tools)]
    return texts


#: word-level pieces: a name (starting with a letter or ``_``) with the run of punctuation ending
#: in ``[`` that opens it (``"], [above"``, ``": [[on"``: the list format's atom or action
#: opener and its predicate are one piece); a word (letters, digits, ``_``, ``-``) with the
#: ``", "`` or ``" "`` before it; a run of other non-space characters, with its leading ``", "``
#: or ``" "``, that may go on over single spaces (``"]]"``, ``"]]</"``); or a run of whitespace.
#: The list format then takes one piece per atom head and one per argument (``[on, 3, 1]``:
#: ``[on``, ``, 3``, ``, 1``, ``]``).  Every character of a text is in exactly one piece, so
#: decoding (concatenation) gives the text back exactly.
#: (the opener of an atom head, up to its ``[``; a predicate or action name)
OPENER, NAME = r"(?:,? )?(?:[^\w\s]+ )*[^\w\s]*\[", r"[A-Za-z_][\w\-]*"
WORD_PATTERN = rf"{OPENER}{NAME}|(?:,? )?[\w\-]+|(?:,? )?[^\w\s]+(?: [^\w\s]+)*|\s+"
#: words every word-level vocabulary holds whatever its corpus: the integers of the paper's list
#: format (object names) up to this bound, with and without their leading space
RESERVED_INTEGERS = 100


def train_tokenizer(
    texts: Iterable[str], kind: Literal["word", "bpe"] = "word", vocab_size: int = 4096
) -> "PreTrainedTokenizerFast":  # noqa: F821 - transformers is imported lazily
    """A fast tokenizer trained on ``texts``, with sct's special tokens and chat template.

    ``word``: one token per word or punctuation mark with its leading space (small vocabularies
    such as PDDL names and the list format); decoding gives back exactly the text encoded when
    every piece is in the vocabulary (a piece that is not becomes ``<unk>``); the integers below
    ``RESERVED_INTEGERS`` are always in it.  ``bpe``: byte-level BPE that can encode any text.
    """
    from tokenizers import Regex, Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import PreTrainedTokenizerFast

    texts = list(texts)
    if kind == "word":
        tokenizer = Tokenizer(models.WordLevel(unk_token=UNK))
        tokenizer.pre_tokenizer = pre_tokenizers.Split(Regex(WORD_PATTERN), behavior="isolated")
        tokenizer.decoder = decoders.Fuse()  # the pieces hold their spaces: concatenate them
        trainer = trainers.WordLevelTrainer(vocab_size=vocab_size, special_tokens=list(SPECIAL_TOKENS))
        texts.append("".join(f"{i} {i}, {i},{i}\n" for i in range(RESERVED_INTEGERS)))
        texts.append(_opener_pieces(texts))
    elif kind == "bpe":
        tokenizer = Tokenizer(models.BPE(unk_token=None))
        tokenizer.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
        tokenizer.decoder = decoders.ByteLevel()
        trainer = trainers.BpeTrainer(
            vocab_size=vocab_size,
            special_tokens=list(SPECIAL_TOKENS),
            initial_alphabet=pre_tokenizers.ByteLevel.alphabet(),
        )
    else:
        raise ValueError(f"tokenizer kind must be 'word' or 'bpe', got {kind!r}")
    tokenizer.train_from_iterator(texts, trainer=trainer)
    wrapped = PreTrainedTokenizerFast(
        tokenizer_object=tokenizer, bos_token=BOS, eos_token=EOS, pad_token=PAD, unk_token=UNK,
        additional_special_tokens=list(ROLE_TOKENS), clean_up_tokenization_spaces=False,
    )
    wrapped.chat_template = CHAT_TEMPLATE
    return wrapped


def _opener_pieces(texts: list[str]) -> str:
    """Every opener seen in ``texts`` joined to every name seen after an opener, and each such name
    alone (bare, after a space, after ``", "``), so that a predicate met where it never stood in
    training (``": [[top"`` where only ``"], [top"`` was seen, or ``"unstack"`` in prose) is
    still a known piece."""
    import re

    fused = re.compile(f"({OPENER})({NAME})")
    openers, names = set(), set()
    for text in texts:
        for opener, name in fused.findall(text):
            openers.add(opener)
            names.add(name)
    fused_pieces = "".join(f"{opener}{name}\n" for opener in sorted(openers) for name in sorted(names))
    return fused_pieces + "".join(f"{name} {name}, {name}\n" for name in sorted(names))


def build_tiny_model(
    out_dir: str | Path,
    texts: Iterable[str],
    *,
    tokenizer: Literal["word", "bpe"] = "word",
    vocab_size: int = 4096,
    hidden_size: int = 64,
    num_layers: int = 2,
    num_heads: int = 4,
    intermediate_size: int | None = None,
    max_position_embeddings: int = 1024,
    seed: int = 0,
) -> Path:
    """Create a randomly initialised Llama-config model and its tokenizer in ``out_dir``.

    The tokenizer is trained on ``texts``; the model's vocabulary is the tokenizer's.  Returns
    the directory, ready for ``AutoModelForCausalLM.from_pretrained`` (or ``sct serve``).
    """
    import torch
    from transformers import GenerationConfig, LlamaConfig, LlamaForCausalLM

    out = Path(out_dir)
    tok = train_tokenizer(texts, tokenizer, vocab_size)
    config = LlamaConfig(
        vocab_size=len(tok),
        hidden_size=hidden_size,
        intermediate_size=intermediate_size or 4 * hidden_size,
        num_hidden_layers=num_layers,
        num_attention_heads=num_heads,
        num_key_value_heads=num_heads,
        max_position_embeddings=max_position_embeddings,
        bos_token_id=tok.bos_token_id,
        eos_token_id=tok.eos_token_id,
        pad_token_id=tok.pad_token_id,
        tie_word_embeddings=True,
    )
    torch.manual_seed(seed)
    model = LlamaForCausalLM(config)
    model.generation_config = GenerationConfig(
        bos_token_id=tok.bos_token_id, eos_token_id=tok.eos_token_id, pad_token_id=tok.pad_token_id
    )
    out.mkdir(parents=True, exist_ok=True)
    model.save_pretrained(out)
    tok.save_pretrained(out)
    return out

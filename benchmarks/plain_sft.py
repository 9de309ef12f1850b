"""The peer of sct's SFT: a plain PyTorch loop on a `sct run` folder's data, with held-out success
measured every few steps — how batch size, learning rate and steps move a model built from scratch.

The model is a fresh Llama of the given size on the run's tokenizer (``RUN/models/base``);
batches are length-grouped in random order (sct's ``LengthGroupedBatches``) and padded, the
loss is on the assistant turn only, AdamW with linear warmup and cosine decay, gradients
clipped at 1.0.  Every ``--eval-every`` steps the model answers
``--eval-n`` held-out prompts greedily (batched) and each plan is validated by sct.

    .venv/bin/python benchmarks/plain_sft.py RUN [--batch 8] [--lr 5e-4] [--steps 2200] [--eval-every 600] [--threads 1]

The levers: ``--tokenizer DIR`` (another tokenizer for the same rows), ``--hidden``,
``--layers``, ``--heads``, ``--curriculum`` (the first epoch from short to long optimal plans),
``--prompt-loss`` (the loss on the prompt's tokens too), ``--weight-decay``, ``--beta2``.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from pathlib import Path

from harness import console


def encode(tokenizer, row: dict) -> tuple[list[int], int]:
    """Token ids of the whole conversation and the length of its prompt part."""
    prompt = tokenizer.apply_chat_template(row["messages"][:-1], tokenize=False, add_generation_prompt=True)
    full = tokenizer.apply_chat_template(row["messages"], tokenize=False)
    return tokenizer(full, add_special_tokens=False)["input_ids"], len(tokenizer(prompt, add_special_tokens=False)["input_ids"])


def batches(lengths: list[int], size: int):
    """Endless batches of similar length in random order: sct's ``LengthGroupedBatches``, epoch by epoch."""
    from sct_train.sft import LengthGroupedBatches

    sampler = LengthGroupedBatches(lengths, size, seed=0)
    for epoch in itertools.count():
        sampler.set_epoch(epoch)
        order = list(sampler)
        yield from (order[i:i + size] for i in range(0, len(order), size))


def curriculum(rows: list[dict], lengths: list[int], size: int):
    """The first epoch in batches of rising optimal plan length (shuffled within windows of 20
    batches), then ``batches``."""
    import random

    rng = random.Random(0)
    order = sorted(range(len(rows)), key=lambda i: (rows[i]["optimal_length"], rng.random()))
    first = [order[i:i + size] for i in range(0, len(order), size)]
    for start in range(0, len(first), 20):
        window = first[start:start + 20]
        rng.shuffle(window)
        yield from window
    yield from batches(lengths, size)


def success_rate(sct, model, tokenizer, rows: list[dict], max_tokens: int) -> float:
    import torch

    from sct_sdk.errors import SctError
    from sct_sdk.model import Task

    domain = sct.domain_sources.get(rows[0]["domain"]).load_domain()
    prompts = [tokenizer.apply_chat_template(r["messages"][:-1], tokenize=False, add_generation_prompt=True) for r in rows]
    solved = 0
    model.eval()
    for start in range(0, len(prompts), 50):
        enc = tokenizer(prompts[start:start + 50], return_tensors="pt", padding=True, padding_side="left",
                        add_special_tokens=False)
        with torch.no_grad():
            out = model.generate(**enc, max_new_tokens=max_tokens, do_sample=False, pad_token_id=tokenizer.pad_token_id,
                                 eos_token_id=tokenizer.eos_token_id)
        texts = tokenizer.batch_decode(out[:, enc["input_ids"].shape[1]:], skip_special_tokens=True)
        for row, text in zip(rows[start:start + 50], texts):
            task = Task(domain, sct.parse_problem(row["problem_pddl"], domain, row["id"]))
            try:
                solved += sct.validate(task, sct.parse_plan(text, task)).success
            except SctError:
                pass  # no plan, or one naming unknown objects: not solved
    model.train()
    return solved / len(rows)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", help="a `sct run` output folder (its data/ and models/base)")
    parser.add_argument("--batch", type=int, default=8)
    parser.add_argument("--lr", type=float, default=5e-4)
    parser.add_argument("--steps", type=int, default=2200)
    parser.add_argument("--warmup", type=int, default=50)
    parser.add_argument("--hidden", type=int, default=192)
    parser.add_argument("--layers", type=int, default=4)
    parser.add_argument("--eval-every", type=int, default=600)
    parser.add_argument("--eval-n", type=int, default=100)
    parser.add_argument("--max-tokens", type=int, default=130)
    parser.add_argument("--heads", type=int, default=4)
    parser.add_argument("--tokenizer", help="a tokenizer directory to use instead of RUN/models/base's")
    parser.add_argument("--curriculum", action="store_true", help="the first epoch from short to long plans")
    parser.add_argument("--prompt-loss", action="store_true", help="the loss on the prompt's tokens too")
    parser.add_argument("--weight-decay", type=float, default=0.0)
    parser.add_argument("--beta2", type=float, default=0.999, help="AdamW's second-moment decay")
    parser.add_argument("--threads", type=int, default=None,
                        help="torch threads (1: two runs side by side on 2 cores without oversubscription)")
    args = parser.parse_args()

    import torch
    from transformers import AutoTokenizer, LlamaConfig, LlamaForCausalLM

    from sct_sdk import Sct
    from sct_train.rows import load_rows

    torch.manual_seed(0)
    if args.threads:
        torch.set_num_threads(args.threads)
    run = Path(args.run)
    tokenizer = AutoTokenizer.from_pretrained(args.tokenizer or run / "models" / "base")
    rows = load_rows(run / "data", "train")
    train = [encode(tokenizer, row) for row in rows]
    held = load_rows(run / "data", "held_out")[: args.eval_n]
    config = LlamaConfig(vocab_size=len(tokenizer), hidden_size=args.hidden, intermediate_size=4 * args.hidden,
                         num_hidden_layers=args.layers, num_attention_heads=args.heads, num_key_value_heads=args.heads,
                         max_position_embeddings=1024, tie_word_embeddings=True, pad_token_id=tokenizer.pad_token_id,
                         bos_token_id=tokenizer.bos_token_id, eos_token_id=tokenizer.eos_token_id)
    model = LlamaForCausalLM(config)
    optimizer = torch.optim.AdamW(model.parameters(), lr=args.lr, betas=(0.9, args.beta2), weight_decay=args.weight_decay)
    console.print(f"{vars(args)}; {sum(p.numel() for p in model.parameters()):,} parameters, {len(train)} rows")
    sct = Sct()
    lengths = [len(ids) for ids, _ in train]
    stream = curriculum(rows, lengths, args.batch) if args.curriculum else batches(lengths, args.batch)
    started, window = time.perf_counter(), []
    for step in range(1, args.steps + 1):
        batch = [train[i] for i in next(stream)]
        width = max(len(ids) for ids, _ in batch)
        ids = torch.full((len(batch), width), tokenizer.pad_token_id)
        labels = torch.full((len(batch), width), -100)
        mask = torch.zeros((len(batch), width), dtype=torch.long)
        for row, (tokens, prompt) in enumerate(batch):
            ids[row, :len(tokens)] = torch.tensor(tokens)
            mask[row, :len(tokens)] = 1
            first = 0 if args.prompt_loss else prompt
            labels[row, first:len(tokens)] = torch.tensor(tokens[first:])
        warm = step / args.warmup
        decay = 0.5 * (1 + math.cos(math.pi * (step - args.warmup) / max(1, args.steps - args.warmup)))
        for group in optimizer.param_groups:
            group["lr"] = args.lr * (warm if step < args.warmup else decay)
        loss = model(input_ids=ids, attention_mask=mask, labels=labels).loss
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        optimizer.step()
        optimizer.zero_grad()
        window.append(loss.item())
        if step % 100 == 0:
            console.print(f"step {step}  loss {sum(window) / len(window):.3f}  {time.perf_counter() - started:.0f} s")
            window = []
        if step % args.eval_every == 0 or step == args.steps:
            rate = success_rate(sct, model, tokenizer, held, args.max_tokens)
            console.print(f"EVAL step {step}: held-out success {rate:.2f} ({len(held)} problems, "
                          f"{step * args.batch} examples seen, {time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()

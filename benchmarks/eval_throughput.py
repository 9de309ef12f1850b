"""Evaluation throughput of a local model in ``sct eval``: one ``generate`` per task vs batched.

Builds a small Llama (4 layers, hidden 192, word-level tokenizer trained on Blocksworld
evaluation prompts of another seed), loads it twice in this process, and evaluates the same
bw-classic tasks greedily (direct prompting) with ``sct_eval.evaluate``: once with
``max_batch = 1`` (one ``generate`` per task, what every model got before batching) and once
with ``max_batch`` (default 32: ``chat_batch`` over prompts of similar length).  Prints
problems per second for each, the ratio, and whether the two gave the same records.

    .venv/bin/python benchmarks/eval_throughput.py [--n 64] [--max-tokens 160] [--max-batch 32]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_HUB_DISABLE_TELEMETRY", "1")
os.environ.setdefault("TQDM_DISABLE", "1")

from sct_sdk import Sct, create_plugin_manager, hookimpl  # noqa: E402 - after the environment

SUITE = "bw-classic"


class LocalModels:
    """A plugin registering the given model objects (each under its ``name``)."""

    def __init__(self, *models: Any):
        self.models = models

    @hookimpl
    def sct_register_models(self, register) -> None:
        for model in self.models:
            register(model)


def timed_eval(sct: Any, model: Any, n: int, max_tokens: int, out: Path) -> tuple[float, list[dict]]:
    """Wall seconds of ``sct_eval.evaluate`` of ``model`` on ``n`` tasks, and its records."""
    from sct_eval import EvalOptions, Method, evaluate

    start = time.perf_counter()
    result = evaluate(sct, [model.name], [SUITE], [Method("direct")], out, n=n,
                      options=EvalOptions(max_tokens=max_tokens, timeout=None), plots=False)
    return time.perf_counter() - start, result.records


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=64, help="tasks evaluated")
    parser.add_argument("--max-tokens", type=int, default=160)
    parser.add_argument("--max-batch", type=int, default=32)
    parser.add_argument("--device", default="cpu", help="cpu, cuda, ...")
    args = parser.parse_args()

    import torch
    from transformers import AutoModelForCausalLM

    from sct_eval import Method
    from sct_eval.sources import load_tasks
    from sct_hf import HFModel, build_tiny_model

    corpus = [m["content"] for t in load_tasks(Sct(), SUITE, args.n, 1) for m in Method("direct").messages(t.task)]
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        model_dir = build_tiny_model(Path(tmp) / "llama", corpus, hidden_size=192, num_layers=4, num_heads=4,
                                     max_position_embeddings=2048)
        parameters = AutoModelForCausalLM.from_pretrained(model_dir).num_parameters()
        single = HFModel(model_dir, name="single", device=args.device).load()
        single.max_batch = 1
        batched = HFModel(model_dir, name="batched", device=args.device).load()
        batched.max_batch = args.max_batch
        sct = Sct(create_plugin_manager(plugins=[LocalModels(single, batched)]))
        warm = [{"role": "user", "content": corpus[1][:200]}]
        for model in (single, batched):  # first-call allocations out of the timing
            model.chat(warm, max_tokens=4, temperature=0)
        single_s, single_records = timed_eval(sct, single, args.n, args.max_tokens, Path(tmp) / "single")
        batched_s, batched_records = timed_eval(sct, batched, args.n, args.max_tokens, Path(tmp) / "batched")

    def answers(records: list[dict]) -> list[tuple]:
        return [(r["task"], r["completion"], r["completion_tokens"], r["category"]) for r in records]

    prompt_tokens = [r["prompt_tokens"] for r in single_records]
    print(f"{args.n} {SUITE} tasks, direct, greedy, max_tokens={args.max_tokens}; Llama 4 layers x 192, "
          f"{parameters:,} parameters, prompts of {min(prompt_tokens)}-{max(prompt_tokens)} tokens; {args.device}, "
          f"torch {torch.__version__}, {torch.get_num_threads()} threads, {os.cpu_count()} CPUs, "
          f"load average {load_before:.1f} before / {os.getloadavg()[0]:.1f} after")
    print("| mode | generate calls | seconds | problems/s | generated tokens/s |")
    print("|---|---:|---:|---:|---:|")
    for label, calls, seconds, records in (
            ("one task per generate (max_batch 1)", args.n, single_s, single_records),
            (f"batched (max_batch {args.max_batch})", -(-args.n // args.max_batch), batched_s, batched_records)):
        generated = sum(r["completion_tokens"] for r in records)
        print(f"| {label} | {calls} | {seconds:.1f} | {args.n / seconds:.2f} | {generated / seconds:.0f} |")
    print(f"batched / single: {single_s / batched_s:.2f}x problems/s; "
          f"same records (completion, tokens, verdict): {answers(single_records) == answers(batched_records)}")

if __name__ == "__main__":
    main()

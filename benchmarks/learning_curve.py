"""The small model's learning curve on held-out Blocksworld, and training throughput.

Five models are evaluated greedily on the same held-out problems: the untrained model, SFT
on plan-only targets, SFT on symbol-only traces, SFT on symbolic CoT, and SFT (plan-only)
followed by CPO.  All start from one randomly initialised Llama model whose BPE tokenizer is
trained on the three datasets, which hold the same problems (one build per CoT writer, same
seed).  Throughput is tokens per second of the SFT and RL steps, beside a plain PyTorch loop
(forward, backward, AdamW) over the same model and batches as the peer.

    .venv/bin/python benchmarks/learning_curve.py [--n 400] [--epochs 3] [--eval-n 30] [--out runs/bench-curve]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from harness import console
from rich.table import Table

from sct_sdk import Sct

COTS = ("none", "symbol-only", "symbolic")


def build_data(out: Path, n: int) -> dict[str, Path]:
    from sct_data import BuildConfig, build_dataset, single_domain_mix
    from sct_sdk import Sct

    sct = Sct()
    mix = single_domain_mix(sct, domain="blocksworld", n=n, held_out=0.1, weights=(1, 0, 0, 0), max_length=6)
    folders = {}
    for cot in COTS:
        folders[cot] = out / "data" / cot
        build_dataset(sct, folders[cot], BuildConfig(mix=mix, cot=cot), workers=2)
    return folders


def build_base(out: Path, folders: dict[str, Path]) -> str:
    from sct_hf.tiny import build_tiny_model
    from sct_train.rows import load_rows

    folder = out / "base"
    if not (folder / "config.json").is_file():
        texts = [m["content"] for f in folders.values() for row in load_rows(f) for m in row["messages"]]
        build_tiny_model(folder, texts, tokenizer="bpe", hidden_size=128, num_layers=4, num_heads=4,
                         max_position_embeddings=4096)
    return str(folder)


def plain_torch_tokens_per_second(model_dir: str, data: Path, batch: int = 8, steps: int = 10) -> float:
    """The peer: a bare PyTorch loop on the same model, tokenizer and rows (full sequences)."""
    import torch
    from transformers import AutoModelForCausalLM, AutoTokenizer

    from sct_train.rows import load_rows

    tokenizer = AutoTokenizer.from_pretrained(model_dir)
    model = AutoModelForCausalLM.from_pretrained(model_dir)
    optimizer = torch.optim.AdamW(model.parameters(), lr=1e-3)
    rows = load_rows(data)[: batch * steps]
    texts = [tokenizer.apply_chat_template(r["messages"], tokenize=False) for r in rows]
    tokens, started = 0, time.perf_counter()
    for i in range(steps):
        enc = tokenizer(texts[i * batch:(i + 1) * batch], return_tensors="pt", padding=True, add_special_tokens=False)
        loss = model(**enc, labels=enc["input_ids"]).loss
        loss.backward()
        optimizer.step()
        optimizer.zero_grad()
        tokens += int(enc["attention_mask"].sum())
    return tokens / (time.perf_counter() - started)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=400, help="training problems")
    parser.add_argument("--epochs", type=float, default=3.0)
    parser.add_argument("--rl-steps", type=int, default=40)
    parser.add_argument("--eval-n", type=int, default=30)
    parser.add_argument("--out", default="runs/bench-curve")
    args = parser.parse_args()

    from sct_eval import EvalOptions, Method, evaluate
    import tomllib

    from sct_run.config import default_text
    from sct_sdk.configs import from_mapping
    from sct_train.runtime import quiet_libraries
    from sct_train.settings import RLSettings, SFTSettings
    from sct_train.sft import train_sft

    quiet_libraries()
    default = tomllib.loads(default_text())
    DEFAULT_SFT, DEFAULT_RL = default["sft"], default["rl"]
    out = Path(args.out)
    sct = Sct()
    started = time.perf_counter()
    folders = build_data(out, args.n)
    console.print(f"data: {args.n} problems x {len(COTS)} CoT writers in {time.perf_counter() - started:.0f} s")
    base = build_base(out, folders)
    models, summaries = {"untrained": base}, {}
    for cot in COTS:
        settings = from_mapping(SFTSettings, {**DEFAULT_SFT, "max_length": 4096, "epochs": args.epochs,
                                              "model": base, "data": str(folders[cot]),
                                              "output_dir": str(out / f"sft-{cot}")})
        summaries[f"SFT {cot}"] = train_sft(settings)
        models[f"SFT {cot}"] = summaries[f"SFT {cot}"].model
        console.print(f"SFT {cot}: {summaries[f'SFT {cot}'].throughput['seconds']:.0f} s")
    from sct_train.rl import train_rl

    rl = from_mapping(RLSettings, {**DEFAULT_RL, "max_steps": args.rl_steps, "model": models["SFT none"],
                                   "data": str(folders["none"]), "output_dir": str(out / "rl-cpo")})
    summaries["SFT none + CPO"] = train_rl(rl, sct)
    models["SFT none + CPO"] = summaries["SFT none + CPO"].model

    # the held-out problems are the same in the three builds; plan-only rows stand for them
    max_tokens = {"SFT symbolic": 3000, "SFT symbol-only": 900}
    table = Table(title=f"held-out Blocksworld (optimal length <= 6), {args.eval_n} problems, greedy")
    for column in ("model", "success rate", "progress score", "mean tokens", "no-final", "invalid-step", "eval s"):
        table.add_column(column, justify="right")
    results = {}
    for label, model in models.items():
        t0 = time.perf_counter()
        result = evaluate(sct, [model], [str(folders["none"])], [Method("direct")], out / "eval" / label.replace(" ", "_"),
                          n=args.eval_n, options=EvalOptions(max_tokens=max_tokens.get(label, 160), concurrency=1),
                          plots=False)
        overall = result.summary["runs"][0]["overall"]
        results[label] = overall
        table.add_row(label, f"{overall['success_rate']:.2f}", f"{overall['progress_score']:.2f}",
                      f"{overall['mean_completion_tokens'] or 0:.0f}", str(overall["failures"]["no-final"]),
                      str(overall["failures"]["invalid-step"]), f"{time.perf_counter() - t0:.0f}")
    console.print(table)

    # throughput side by side, measured now under the same machine load: sct's SFT step (trl)
    # against the plain loop, 10 steps each on the same model, rows and batch size
    paired = from_mapping(SFTSettings, {**DEFAULT_SFT, "max_steps": 10, "save_steps": 1000, "logging_steps": 1,
                                        "model": base, "data": str(folders["none"]),
                                        "output_dir": str(out / "throughput-sft")})
    import shutil

    shutil.rmtree(paired.output_dir, ignore_errors=True)
    sct_rate = train_sft(paired).throughput["tokens_per_second"]
    peer = plain_torch_tokens_per_second(base, folders["none"])
    speed = Table(title="training throughput (tokens/s: prompt + completion tokens through forward and backward)")
    for column in ("stage", "steps", "seconds", "tokens/s"):
        speed.add_column(column, justify="right")
    for label, summary in summaries.items():
        t = summary.throughput
        speed.add_row(label, str(t["steps"]), f"{t['seconds']:.0f}", f"{t['tokens_per_second']:.0f}")
    console.print(speed)
    console.print(f"same load, 10 steps of batch 8 (plan-only rows): sct SFT (trl) {sct_rate:.0f} tokens/s, "
                  f"plain PyTorch loop {peer:.0f} tokens/s: sct / plain = {sct_rate / peer:.2f}")
    (out / "learning_curve.json").write_text(json.dumps(
        {"results": results, "throughput": {k: s["throughput"] for k, s in summaries.items()},
         "paired_sft_tokens_per_second": sct_rate, "plain_torch_tokens_per_second": peer, "args": vars(args)}, indent=2, default=str))
    console.print(f"total {time.perf_counter() - started:.0f} s; {out / 'learning_curve.json'}")


if __name__ == "__main__":
    main()

"""The embedded default's learning curve: held-out success against SFT steps, and SFT throughput.

The data, the base model and the SFT settings are those of `sct run`'s embedded default (or of
``--config``); SFT keeps a checkpoint every ``--every`` steps, and each checkpoint is evaluated
greedily (batched) on the held-out split and, with ``--suite``, on more suites.  Then the SFT
step's throughput is measured beside a plain PyTorch loop (forward, backward, AdamW) over the
same model and the same padded batches, in the same run.

    .venv/bin/python benchmarks/learning_curve.py [--config FILE] [--every 250] [--eval-n 200] [--out runs/bench-curve]
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from dataclasses import replace
from pathlib import Path

from harness import console
from rich.table import Table

from sct_sdk import Sct
from sct_sdk.prompts import record_prompt_style


def plain_torch_tokens_per_second(model_dir: str, data: str, batch: int, steps: int = 20) -> float:
    """The peer: a bare PyTorch loop on the same model, tokenizer and rows (padded batches)."""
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
    parser.add_argument("--config", default=None, help="a run config [default: the embedded default]")
    parser.add_argument("--every", type=int, default=250, help="SFT steps between evaluated checkpoints")
    parser.add_argument("--eval-n", type=int, default=200)
    parser.add_argument("--suite", action="append", default=[], help="more suites to evaluate each checkpoint on")
    parser.add_argument("--out", default="runs/bench-curve")
    args = parser.parse_args()

    from sct_eval import EvalOptions, Method, evaluate
    from sct_run.config import load_run_config
    from sct_run.pipeline import Pipeline
    from sct_train.runtime import quiet_libraries
    from sct_train.sft import train_sft

    quiet_libraries()
    out = Path(args.out)
    sct = Sct()
    config = load_run_config(args.config)
    pipeline = Pipeline(sct, config, out / "run")
    started = time.perf_counter()
    _, data, base = pipeline.prepare()
    console.print(f"data and base model: {time.perf_counter() - started:.0f} s; "
                  f"{data['train']} training, {data['held_out']} held-out problems; {base.get('parameters')} parameters")
    settings = config.trainer("sft", base["model"], data["folder"], str(out / "sft"))
    settings = replace(settings, save_steps=args.every, save_total_limit=10_000)
    summary = train_sft(settings)
    checkpoints = sorted((p for p in Path(settings.output_dir).glob("checkpoint-*")), key=lambda p: int(p.name.split("-")[1]))
    table = Table(title=f"SFT learning curve: greedy success / progress on {args.eval_n} held-out problems"
                        + (f" and {', '.join(args.suite)}" if args.suite else ""))
    for column in ("step", "examples seen", "train loss", "held-out success", "held-out progress", *args.suite):
        table.add_column(column, justify="right")
    losses = {e["step"]: e["loss"] for e in summary["log"] if "loss" in e}
    curve = []
    for checkpoint in checkpoints:
        step = int(checkpoint.name.split("-")[1])
        record_prompt_style(checkpoint, data["prompt_style"])  # trainer checkpoints record no style
        result = evaluate(sct, [str(checkpoint)], [data["folder"], *args.suite], [Method("direct")],
                          out / "eval" / checkpoint.name, n=args.eval_n,
                          options=EvalOptions(max_tokens=config.eval.max_tokens, concurrency=1), plots=False)
        run = result.summary["runs"][0]
        held = next(s for name, s in run["suites"].items() if name not in args.suite)
        loss = losses.get(max((s for s in losses if s <= step), default=0))
        row = {"step": step, "examples": step * settings.per_device_batch_size * settings.gradient_accumulation_steps,
               "loss": loss, "success": held["success_rate"], "progress": held["progress_score"],
               "suites": {s: run["suites"][s]["success_rate"] for s in args.suite}}
        curve.append(row)
        table.add_row(str(step), str(row["examples"]), "-" if loss is None else f"{loss:.3f}", f"{row['success']:.2f}",
                      f"{row['progress']:.2f}", *(f"{row['suites'][s]:.2f}" for s in args.suite))
    console.print(table)

    # throughput side by side, measured now under the same machine load
    paired = replace(settings, output_dir=str(out / "throughput-sft"), max_steps=20, save_steps=1000, logging_steps=1)
    shutil.rmtree(paired.output_dir, ignore_errors=True)
    sct_rate = train_sft(paired)["throughput"]["tokens_per_second"]
    peer = plain_torch_tokens_per_second(base["model"], data["folder"], settings.per_device_batch_size)
    console.print(f"SFT {summary['global_step']} steps in {summary['throughput']['seconds']:.0f} s "
                  f"({summary['throughput']['tokens_per_second']:.0f} tokens/s)")
    console.print(f"same load, 20 steps of batch {settings.per_device_batch_size}: sct SFT (trl) {sct_rate:.0f} tokens/s, "
                  f"plain PyTorch loop {peer:.0f} tokens/s: sct / plain = {sct_rate / peer:.2f}")
    (out / "learning_curve.json").write_text(json.dumps(
        {"curve": curve, "sft": summary["throughput"], "paired_sft_tokens_per_second": sct_rate,
         "plain_torch_tokens_per_second": peer, "args": vars(args)}, indent=2, default=str))
    console.print(f"total {time.perf_counter() - started:.0f} s; {out / 'learning_curve.json'}")


if __name__ == "__main__":
    main()

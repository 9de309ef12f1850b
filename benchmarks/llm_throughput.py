"""Evaluation throughput through litellm against the local model server (``sct serve``).

Builds a tiny model, serves it on 127.0.0.1, and sends the same requests three ways at each
concurrency: a bare ``httpx`` client (the floor), ``LiteLLMModel.abatch`` (what sct's
evaluation uses), and ``LiteLLMModel.abatch`` again with every reply already in the response
cache (a resumed run).  Prints requests per second, mean latency, and the client CPU time per
request (this process only: the overhead sct adds, and the number least disturbed by load).

    .venv/bin/python benchmarks/llm_throughput.py [--requests 48] [--max-tokens 8] [--rounds 3] [--concurrency 1 4 16]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("LITELLM_LOCAL_MODEL_COST_MAP", "True")
os.environ.setdefault("TQDM_DISABLE", "1")

#: the words the tiny model's tokenizer is trained on, and the prompts are made of
CORPUS = ["(on a b) (clear a) (ontable b)", "<FINAL>[[unstack, a, b], [put-down, a]]</FINAL>", "stack unstack plan"]


def prompts(n: int) -> list[list[dict]]:
    words = " ".join(CORPUS).split()
    return [[{"role": "user", "content": f"{words[i % len(words)]} {words[(3 * i) % len(words)]} {i}"}]
            for i in range(n)]


async def bare(url: str, conversations: list[list[dict]], concurrency: int, max_tokens: int) -> list[float]:
    """Latencies of plain ``httpx`` POSTs, at most ``concurrency`` in flight."""
    import httpx

    gate = asyncio.Semaphore(concurrency)
    async with httpx.AsyncClient(base_url=url, timeout=120, limits=httpx.Limits(max_connections=concurrency)) as client:
        async def one(messages: list[dict]) -> float:
            async with gate:
                start = time.perf_counter()
                response = await client.post("/chat/completions", json={
                    "model": "tiny", "messages": messages, "max_tokens": max_tokens, "temperature": 0})
                response.raise_for_status()
                response.json()
                return time.perf_counter() - start

        return list(await asyncio.gather(*(one(m) for m in conversations)))


def through_sct(url: str, conversations, concurrency: int, max_tokens: int, cache_dir: str | None) -> list[float]:
    from sct_litellm import LiteLLMModel

    model = LiteLLMModel("openai/tiny", api_base=url, api_key="x", cache_dir=cache_dir)
    model.batch(conversations, concurrency=concurrency, max_tokens=max_tokens, temperature=0)
    return [call.latency_s for call in model.usage.calls]


def timed(run) -> tuple[float, float, list[float]]:
    """Wall seconds and this process's CPU seconds (the client's: the server is another
    process) of ``run()``, and the latencies it returns."""
    start, cpu = time.perf_counter(), time.process_time()
    latencies = run()
    return time.perf_counter() - start, time.process_time() - cpu, latencies


def measure(url: str, requests: int, concurrency: int, max_tokens: int, rounds: int, tmp: str) -> dict[str, float]:
    """Medians over ``rounds`` interleaved rounds (bare, sct, sct cached), so load drifts hit all three."""
    conversations = prompts(requests)
    runs: dict[str, list[float]] = {name: [] for name in ("bare_rps", "sct_rps", "hit_rps", "bare_ms", "sct_ms",
                                                          "added_ms", "bare_cpu", "sct_cpu", "hit_cpu")}
    for _ in range(rounds):
        seconds, cpu, bare_latencies = timed(lambda: asyncio.run(bare(url, conversations, concurrency, max_tokens)))
        runs["bare_rps"].append(requests / seconds)
        runs["bare_cpu"].append(cpu / requests * 1e3)
        cache = tempfile.mkdtemp(dir=tmp)
        seconds, cpu, sct_latencies = timed(lambda: through_sct(url, conversations, concurrency, max_tokens, cache))
        runs["sct_rps"].append(requests / seconds)
        runs["sct_cpu"].append(cpu / requests * 1e3)
        runs["bare_ms"].append(statistics.mean(bare_latencies) * 1e3)
        runs["sct_ms"].append(statistics.mean(sct_latencies) * 1e3)
        runs["added_ms"].append(runs["sct_ms"][-1] - runs["bare_ms"][-1])
        seconds, cpu, _ = timed(lambda: through_sct(url, conversations, concurrency, max_tokens, cache))
        runs["hit_rps"].append(requests / seconds)
        runs["hit_cpu"].append(cpu / requests * 1e3)
    return {name: statistics.median(values) for name, values in runs.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=48)
    parser.add_argument("--max-tokens", type=int, default=8)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--concurrency", type=int, nargs="+", default=[1, 4, 16])
    args = parser.parse_args()

    from sct_hf import build_tiny_model
    from sct_hf.launch import launch_server

    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        model_dir = build_tiny_model(Path(tmp) / "tiny", CORPUS, hidden_size=64, num_layers=2)
        process, url = launch_server(model_dir)
        try:
            warm = prompts(8)
            asyncio.run(bare(url, warm, 4, args.max_tokens))
            through_sct(url, warm, 4, args.max_tokens, None)  # imports litellm, opens connections
            rows = {k: measure(url, args.requests, k, args.max_tokens, args.rounds, tmp) for k in args.concurrency}
        finally:
            process.terminate()
            process.wait(timeout=10)

    print(f"{args.requests} requests per run, median of {args.rounds} interleaved rounds, "
          f"max_tokens={args.max_tokens}, "
          f"greedy; python {sys.version.split()[0]}, {os.cpu_count()} CPUs, "
          f"load average {load_before:.1f} before / {os.getloadavg()[0]:.1f} after")
    print("| concurrency | bare httpx req/s | sct req/s | sct, all cached req/s | bare latency ms | sct latency ms "
          "| sct adds, latency ms | client CPU ms/req: bare | sct | sct cached |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    for k, row in rows.items():
        print(f"| {k} | {row['bare_rps']:.1f} | {row['sct_rps']:.1f} | {row['hit_rps']:.0f} | {row['bare_ms']:.1f} "
              f"| {row['sct_ms']:.1f} | {row['added_ms']:+.1f} | {row['bare_cpu']:.2f} | {row['sct_cpu']:.2f} "
              f"| {row['hit_cpu']:.2f} |")


if __name__ == "__main__":
    main()

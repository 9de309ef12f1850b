"""Serving latency and throughput of ``sct serve``, with and without streaming.

Builds a tiny model, serves it on 127.0.0.1 (``--max-batch 32``) and sends the same greedy
requests at each concurrency (at most that many in flight, from a bare ``httpx`` client):
whole replies, and streamed ones (server-sent events, ``stream_options.include_usage``).
The peer is the floor: the same conversations generated in this process with
``HFModel.chat_batch``, ``concurrency`` at a time (no HTTP, no queue, no JSON).  Prints
requests and tokens per second, median and p95 latency, the median time to the first
content (streamed), the mean batch the server generated (from ``/health``), and each rate
as a fraction of the floor's.  torch runs one thread in both
processes (``OMP_NUM_THREADS=1`` unless set): on a small shared machine two processes'
thread pools otherwise spin against each other and the figures measure that.

    .venv/bin/python benchmarks/serve.py [--requests 64] [--max-tokens 16] [--rounds 3] [--concurrency 1 8 32]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_HUB_DISABLE_TELEMETRY", "1")
os.environ.setdefault("TQDM_DISABLE", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")  # read by torch at import, here and in the server it starts

#: the words the tiny model's tokenizer is trained on, and the prompts are made of
CORPUS = ["(on a b) (clear a) (ontable b)", "<FINAL>[[unstack, a, b], [put-down, a]]</FINAL>", "stack unstack plan"]


def prompts(n: int) -> list[list[dict]]:
    words = " ".join(CORPUS).split()
    return [[{"role": "user", "content": f"{words[i % len(words)]} {words[(3 * i) % len(words)]} {i % 10}"}]
            for i in range(n)]


async def one(client, messages: list[dict], max_tokens: int, stream: bool) -> tuple[float, float, int]:
    """Latency, time to the first content, and completion tokens of one request."""
    body = {"model": "tiny", "messages": messages, "max_tokens": max_tokens, "temperature": 0}
    start = time.perf_counter()
    if not stream:
        response = await client.post("/chat/completions", json=body)
        response.raise_for_status()
        latency = time.perf_counter() - start
        return latency, latency, response.json()["usage"]["completion_tokens"]
    first, tokens = None, 0
    body |= {"stream": True, "stream_options": {"include_usage": True}}
    async with client.stream("POST", "/chat/completions", json=body) as response:
        response.raise_for_status()
        async for line in response.aiter_lines():
            if not line.startswith("data: ") or line == "data: [DONE]":
                continue
            chunk = json.loads(line.removeprefix("data: "))
            if first is None and any(c["delta"].get("content") for c in chunk["choices"]):
                first = time.perf_counter() - start
            if chunk.get("usage"):
                tokens = chunk["usage"]["completion_tokens"]
    latency = time.perf_counter() - start
    return latency, latency if first is None else first, tokens


async def served(url: str, conversations: list[list[dict]], concurrency: int, max_tokens: int,
                 stream: bool) -> tuple[float, list[tuple[float, float, int]]]:
    """Wall seconds of all requests, at most ``concurrency`` in flight, and each one's figures."""
    import httpx

    gate = asyncio.Semaphore(concurrency)
    limits = httpx.Limits(max_connections=concurrency)
    async with httpx.AsyncClient(base_url=url, timeout=300, limits=limits) as client:
        async def gated(messages: list[dict]) -> tuple[float, float, int]:
            async with gate:
                return await one(client, messages, max_tokens, stream)

        start = time.perf_counter()
        results = await asyncio.gather(*(gated(m) for m in conversations))
        return time.perf_counter() - start, list(results)


def in_process(model, conversations: list[list[dict]], concurrency: int, max_tokens: int) -> tuple[float, int]:
    """Wall seconds and completion tokens of ``chat_batch`` over ``concurrency`` conversations at a time."""
    start, tokens = time.perf_counter(), 0
    for i in range(0, len(conversations), concurrency):
        replies = model.chat_batch(conversations[i:i + concurrency], max_tokens=max_tokens, temperature=0)
        tokens += sum(r.usage.completion_tokens for r in replies)
    return time.perf_counter() - start, tokens


def batches(url: str) -> tuple[int, int]:
    """Requests and generate calls the server has served so far (``/health``)."""
    import httpx

    health = httpx.get(url.removesuffix("/v1") + "/health").json()
    return health["requests"], health["batches"]


def p95(values: list[float]) -> float:
    return sorted(values)[max(0, round(0.95 * len(values)) - 1)]


def measure(url: str, model, requests: int, concurrency: int, max_tokens: int, rounds: int) -> dict[str, dict]:
    """Medians over ``rounds`` interleaved rounds of the floor, whole replies and streamed ones."""
    conversations = prompts(requests)
    runs: dict[str, list[dict]] = {"floor": [], "whole": [], "stream": []}
    for _ in range(rounds):
        seconds, tokens = in_process(model, conversations, concurrency, max_tokens)
        runs["floor"].append({"rps": requests / seconds, "tps": tokens / seconds})
        for kind in ("whole", "stream"):
            before = batches(url)
            seconds, results = asyncio.run(served(url, conversations, concurrency, max_tokens, kind == "stream"))
            after = batches(url)
            latencies, firsts, tokens = [r[0] for r in results], [r[1] for r in results], sum(r[2] for r in results)
            runs[kind].append({"rps": requests / seconds, "tps": tokens / seconds,
                               "p50": statistics.median(latencies) * 1e3, "p95": p95(latencies) * 1e3,
                               "first": statistics.median(firsts) * 1e3,
                               "batch": (after[0] - before[0]) / max(1, after[1] - before[1])})
    return {kind: {key: statistics.median(r[key] for r in values) for key in values[0]}
            for kind, values in runs.items()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=64, help="requests per run")
    parser.add_argument("--max-tokens", type=int, default=16)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--concurrency", type=int, nargs="+", default=[1, 8, 32])
    args = parser.parse_args()

    from sct_hf import HFModel, build_tiny_model
    from sct_hf.launch import launch_server

    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        model_dir = build_tiny_model(Path(tmp) / "tiny", CORPUS, hidden_size=64, num_layers=2,
                                     max_position_embeddings=512)
        model = HFModel(model_dir, name="tiny").load()
        process, url = launch_server(model_dir, "--name", "tiny", "--max-batch", "32")
        try:
            warm = prompts(8)
            in_process(model, warm, 4, args.max_tokens)
            for stream in (False, True):  # opens connections, warms the server's paths
                asyncio.run(served(url, warm, 4, args.max_tokens, stream))
            rows = {k: measure(url, model, args.requests, k, args.max_tokens, args.rounds) for k in args.concurrency}
        finally:
            process.terminate()
            process.wait(timeout=10)

    print(f"{args.requests} requests per run, median of {args.rounds} interleaved rounds, "
          f"max_tokens={args.max_tokens}, greedy; python {sys.version.split()[0]}, {os.cpu_count()} CPUs, "
          f"load average {load_before:.1f} before / {os.getloadavg()[0]:.1f} after")
    print("| concurrency | mode | req/s | tokens/s | of the floor | latency p50 ms | p95 ms | first content ms "
          "| mean batch |")
    print("|---:|---|---:|---:|---:|---:|---:|---:|---:|")
    for k, row in rows.items():
        floor = row["floor"]
        print(f"| {k} | in-process chat_batch (floor) | {floor['rps']:.1f} | {floor['tps']:.0f} | 1.00x | | | "
              f"| {k} |")
        for kind, label in (("whole", "served, whole replies"), ("stream", "served, streamed")):
            r = row[kind]
            print(f"| {k} | {label} | {r['rps']:.1f} | {r['tps']:.0f} | {r['rps'] / floor['rps']:.2f}x "
                  f"| {r['p50']:.0f} | {r['p95']:.0f} | {r['first']:.0f} | {r['batch']:.1f} |")


if __name__ == "__main__":
    main()

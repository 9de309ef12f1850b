"""Loopback round trip to an openpi-protocol policy server: sct's ``PolicyClient`` against a bare
websockets + msgpack client (what ``openpi_client.WebsocketClientPolicy`` does).

    python benchmarks/policy.py [--calls 200] [--size 224]

The server is the reference peer of tests/test_vla.py (openpi's protocol, plain msgpack with
openpi's NumPy hooks) in a child process on 127.0.0.1; it answers each observation with a
chunk of 10 actions.  An observation is what the VLA executor sends per request: two RGB images
(``--size`` square, uint8), the state (6 joints + gripper) and the step's PDDL text.  Rows:
the bare client (pack, send, receive, unpack: the floor), ``PolicyClient.infer``, and
``PolicyClient.infer`` + ``checked_chunk`` + ``policy_observation`` (what the executor runs per
request); median and p95 over ``--calls`` calls after 5 warm-ups, ratios against the bare client.
Needs the ``vla`` extra.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import statistics
import sys
from pathlib import Path

import msgpack
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(Path(__file__).parent), str(ROOT)]

from harness import call_timings, fmt_s, print_table
from sct_vla import PolicyClient, checked_chunk, policy_observation

from tests.test_vla import _openpi_default, _openpi_hook, _serve

PROMPT = "(pick-up b1 t1 r0)"
STATE = [0.1, -1.2, 1.0, 0.0, 1.5, 0.0, 0.0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--size", type=int, default=224)
    args = parser.parse_args()

    context = mp.get_context("spawn")
    parent, child = context.Pipe(duplex=False)
    server = context.Process(target=_serve, args=(child,), daemon=True)
    server.start()
    url = f"ws://127.0.0.1:{parent.recv()}"
    rng = np.random.default_rng(0)
    images = {name: rng.integers(0, 256, (args.size, args.size, 3), dtype=np.uint8)
              for name in ("observation/image", "observation/wrist_image")}
    observation = {**images, "observation/state": np.asarray(STATE, np.float32), "prompt": PROMPT, "rows": 10}

    from websockets.sync.client import connect

    rows = []
    with connect(url, compression=None, max_size=None) as bare:
        msgpack.unpackb(bare.recv(), object_hook=_openpi_hook)  # metadata

        def bare_call():
            bare.send(msgpack.packb(observation, default=_openpi_default))
            return msgpack.unpackb(bare.recv(), object_hook=_openpi_hook)

        floor = call_timings(bare_call, args.calls)
    with PolicyClient(url) as client:
        infer = call_timings(lambda: client.infer(observation), args.calls)

        def executor_request():
            sent = {**policy_observation(PROMPT, STATE, images), "rows": 10}
            return checked_chunk(client.infer(sent), start_xyz=(0.3, 0.0, 0.2))

        full = call_timings(executor_request, args.calls)
    server.kill()
    base = statistics.median(floor)
    for label, times in (("bare websockets + msgpack (openpi_client's way)", floor),
                         ("PolicyClient.infer", infer),
                         ("policy_observation + PolicyClient.infer + checked_chunk", full)):
        median = statistics.median(times)
        p95 = sorted(times)[int(0.95 * (len(times) - 1))]
        rows.append([label, fmt_s(median), fmt_s(p95), f"{median / base:.2f}x"])
    megabytes = len(msgpack.packb(observation, default=_openpi_default)) / 1e6
    print_table(f"policy round trip on loopback: {args.calls} calls, observation {megabytes:.2f} MB "
                f"(2 images {args.size}x{args.size}), reply 10 x 7", ["call", "median", "p95", "/ bare"], rows)


if __name__ == "__main__":
    main()

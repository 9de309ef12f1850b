"""The policy link of the VLA executor: openpi's wire format, the client against a policy server
in a child process (chunks, an error frame, a close, silence), and chunks refused before motion."""

from __future__ import annotations

import multiprocessing as mp
import time
import traceback

import msgpack  # the vla extra, installed by the README's commands: these tests never skip
import numpy as np
import pytest
from sct_vla import (
    ChunkError,
    ChunkLimits,
    PolicyClient,
    PolicyError,
    checked_chunk,
    pack,
    policy_observation,
    unpack,
)
from sct_vla.extra import need

from sct_sdk.errors import SctError

METADATA = {"policy": "test-pi0", "action_horizon": 4}


# The oracle: openpi_client.msgpack_numpy's encoding, as openpi publishes it.
def _openpi_default(obj):
    if isinstance(obj, np.ndarray):
        return {b"__ndarray__": True, b"data": obj.tobytes(), b"dtype": obj.dtype.str, b"shape": obj.shape}
    if isinstance(obj, np.generic):
        return {b"__npgeneric__": True, b"data": obj.item(), b"dtype": obj.dtype.str}
    return obj


def _openpi_hook(obj):
    if b"__ndarray__" in obj:
        return np.ndarray(buffer=obj[b"data"], dtype=np.dtype(obj[b"dtype"]), shape=obj[b"shape"])
    if b"__npgeneric__" in obj:
        return np.dtype(obj[b"dtype"]).type(obj[b"data"])
    return obj


def _policy(observation: dict) -> dict:
    mode = observation.get("mode", "chunk")
    if mode == "error":
        raise ValueError("policy exploded")
    if mode == "sleep":
        time.sleep(5)
    rows = int(observation.get("rows", 4))
    actions = np.zeros((rows, 7), dtype=np.float32)
    actions[:, 0] = 0.01  # 1 cm along x a step, gripper open
    return {"actions": actions, "prompt": observation["prompt"],
            "state_sum": np.float32(observation["observation/state"].sum()),
            "image_shape": list(observation["observation/image"].shape)}


def serve_openpi(ready, answerer) -> None:
    """openpi's WebsocketPolicyServer protocol on 127.0.0.1 (its port sent to ``ready``): metadata
    first, a reply per observation, a text frame (the traceback) and close 1011 on an error.
    ``answerer(path)`` gives each connection its function from an observation to the reply;
    ``None`` for a reply closes the connection without one."""
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.server import serve

    def handler(connection):
        answer = answerer(connection.request.path)
        connection.send(msgpack.packb(METADATA, default=_openpi_default))
        while True:
            try:
                observation = msgpack.unpackb(connection.recv(), object_hook=_openpi_hook)
                reply = answer(observation)
                if reply is None:
                    connection.close()
                    return
                connection.send(msgpack.packb(reply, default=_openpi_default))
            except ConnectionClosed:
                return
            except Exception:
                connection.send(traceback.format_exc())
                connection.close(code=1011, reason="Internal server error")
                return

    with serve(handler, "127.0.0.1", 0, compression=None, max_size=None) as server:
        ready.send(server.socket.getsockname()[1])
        server.serve_forever()


def _serve(ready) -> None:
    """The test policy (``_policy``); an observation with ``mode = close`` closes the connection."""
    serve_openpi(ready, lambda path: lambda observation: None if observation.get("mode") == "close"
                 else _policy(observation))


@pytest.fixture(scope="module")
def server_url():
    context = mp.get_context("spawn")
    parent, child = context.Pipe(duplex=False)
    process = context.Process(target=_serve, args=(child,), daemon=True)
    process.start()
    assert parent.poll(30), "the policy server did not start"
    yield f"ws://127.0.0.1:{parent.recv()}"
    process.kill()
    process.join()


def observation(**extra):
    image = np.full((8, 10, 3), 7, dtype=np.uint8)
    return {**policy_observation("(pick-up b1 t1 r0)", [0.1, -1.2, 1.0, 0.0, 1.5, 0.0, 0.0],
                                 {"observation/image": image}), **extra}


def test_frames_are_openpi_frames_both_ways():
    value = {"image": np.arange(24, dtype=np.uint8).reshape(2, 4, 3), "state": np.linspace(0, 1, 7),
             "ids": np.array([[1, 2], [3, 4]], dtype=np.int64), "mask": np.array([True, False]),
             "scale": np.float32(0.5), "prompt": "(stack b1 b2 r0)", "nested": [{"k": np.zeros(2, np.float16)}]}
    raw = msgpack.unpackb(pack(value))  # no hook: the tagged maps as they travel
    assert raw["image"] == {b"__ndarray__": True, b"data": bytes(range(24)), b"dtype": "|u1", b"shape": [2, 4, 3]}
    assert raw["scale"] == {b"__npgeneric__": True, b"data": 0.5, b"dtype": "<f4"}
    for decoded in (unpack(pack(value)), msgpack.unpackb(pack(value), object_hook=_openpi_hook),
                    unpack(msgpack.packb(value, default=_openpi_default))):
        for key in ("image", "state", "ids", "mask"):
            assert decoded[key].dtype == value[key].dtype and np.array_equal(decoded[key], value[key])
        assert decoded["scale"] == np.float32(0.5) and decoded["scale"].dtype == np.float32
        assert decoded["prompt"] == "(stack b1 b2 r0)" and decoded["nested"][0]["k"].dtype == np.float16
    unpack(pack(value))["image"][0, 0, 0] = 9  # decoded arrays are writable


def test_unsendable_and_unreadable_frames_are_errors():
    with pytest.raises(SctError, match="arrays of dtype object cannot be sent"):
        pack({"a": np.array([{}, 1], dtype=object)})
    with pytest.raises(SctError, match="policy wire format: cannot read a frame of 3 bytes"):
        unpack(b"\xc1\xc1\xc1")
    with pytest.raises(SctError, match=r"the policy link needs no_such_vla_module: pip install 'sct\[vla\]'"):
        need("no_such_vla_module")


def test_the_client_reads_metadata_and_chunks(server_url):
    with PolicyClient(server_url) as client:
        assert client.metadata == METADATA
        for rows in (4, 2):  # several observations on one connection
            reply = client.infer(observation(rows=rows))
            assert reply["actions"].shape == (rows, 7) and reply["actions"].dtype == np.float32
            assert reply["prompt"] == "(pick-up b1 t1 r0)" and reply["image_shape"] == [8, 10, 3]
            assert reply["state_sum"] == pytest.approx(1.4)
            chunk = checked_chunk(reply, start_xyz=(0.3, 0.0, 0.2))
            assert np.allclose(chunk.targets[-1], (0.3 + 0.01 * rows, 0.0, 0.2))


def test_an_error_frame_is_the_servers_message_and_the_connection_is_then_closed(server_url):
    with PolicyClient(server_url) as client:
        with pytest.raises(PolicyError, match=r"policy server at ws://127\.0\.0\.1:\d+ failed: "
                                              r"ValueError: policy exploded$"):
            client.infer(observation(mode="error"))
        with pytest.raises(PolicyError, match=r"closed the connection \(code 1011: Internal server error\)"):
            client.infer(observation())
    with PolicyClient(server_url) as client:  # the server serves the next connection
        assert client.infer(observation())["actions"].shape == (4, 7)


def test_a_server_that_closes_or_stays_silent(server_url):
    with PolicyClient(server_url) as client:
        with pytest.raises(PolicyError, match=r"closed the connection \(code 1000\)"):
            client.infer(observation(mode="close"))
    with PolicyClient(server_url, timeout_s=0.5) as client:
        with pytest.raises(PolicyError, match=r"nothing within 0\.5 s \(waiting for the reply to an observation\)"):
            client.infer(observation(mode="sleep"))


def test_unreachable_servers_and_bad_urls():
    import socket

    with socket.socket() as probe:  # a port nothing listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    start = time.monotonic()
    with pytest.raises(PolicyError, match=rf"cannot reach the policy server at ws://127\.0\.0\.1:{port}: "):
        PolicyClient(f"ws://127.0.0.1:{port}", connect_timeout_s=0.3)
    assert time.monotonic() - start < 5
    with pytest.raises(PolicyError, match="'http://127.0.0.1:1' is not a ws:// or wss:// URL"):
        PolicyClient("http://127.0.0.1:1")


def chunk(cells: dict[tuple[int, int], float]) -> dict:
    actions = np.zeros((3, 7))
    for (row, column), value in cells.items():
        actions[row, column] = value
    return {"actions": actions}


@pytest.mark.parametrize("output, message", [
    ({"action": np.zeros((2, 7))}, r"the policy's output has no 'actions' \(keys: action\)"),
    ({"actions": np.zeros(7)}, r"expected shape \(1..50, 7\), got \(7,\)"),
    ({"actions": np.zeros((2, 6))}, r"expected shape \(1..50, 7\), got \(2, 6\)"),
    ({"actions": np.zeros((51, 7))}, r"expected shape \(1..50, 7\), got \(51, 7\)"),
    ({"actions": np.array([["a"] * 7])}, "expected numbers, got dtype <U1"),
    (chunk({(2, 2): np.nan}), "row 2, dz: nan is not a finite number"),
    (chunk({(1, 4): np.inf}), "row 1, dry: inf is not a finite number"),
    (chunk({(0, 0): 0.04, (0, 1): 0.04}), r"row 0: a step of 0\.057 m \(limit 0\.05 m\)"),
    (chunk({(1, 5): -0.3}), r"row 1: a turn of 0\.300 rad \(limit 0\.25 rad\)"),
    (chunk({(2, 6): 1.5}), "row 2, gripper: 1.5 is outside 0..1"),
])
def test_chunks_that_must_not_move_the_arm(output, message):
    with pytest.raises(ChunkError, match=message):
        checked_chunk(output, start_xyz=(0.3, 0.0, 0.2))


def test_a_chunk_whose_target_leaves_the_workspace_is_refused_whole():
    steps = np.zeros((6, 7))
    steps[:, 2] = -0.045  # down 4.5 cm a step from z = 0.2: below the table at the 5th step
    limits = ChunkLimits(workspace_low=(-0.8, -0.8, 0.0))
    with pytest.raises(ChunkError, match=r"row 4: the target leaves the workspace \(z -0\.025 not in \[0, 0\.9\]\)"):
        checked_chunk({"actions": steps}, (0.3, 0.0, 0.2), limits)
    ok = checked_chunk({"actions": steps[:4]}, (0.3, 0.0, 0.2), limits)
    assert len(ok) == 4 and np.allclose(ok.targets[:, 2], [0.155, 0.11, 0.065, 0.02])


@pytest.mark.parametrize("state, images, message", [
    ([0.0] * 6, {}, r"6 joint angles and the gripper \(7 finite numbers\), got shape \(6,\)"),
    ([0.0] * 6 + [np.nan], {}, r"7 finite numbers\), got shape \(7,\)"),
    ([0.0] * 7, {"cam": np.zeros((4, 4, 3), np.float32)}, r"image 'cam' must be uint8 H x W x 3, got float32 \(4, 4, 3\)"),
    ([0.0] * 7, {"cam": np.zeros((4, 4), np.uint8)}, r"image 'cam' must be uint8 H x W x 3, got uint8 \(4, 4\)"),
])
def test_observations_are_checked_before_they_are_sent(state, images, message):
    with pytest.raises(ChunkError, match=message):
        policy_observation("(put-down b1 t1 r0)", state, images)

"""Robot simulation: the ``pybullet`` backend's pieces against pybullet's own, measured in one run.

    python benchmarks/robot.py [--steps 2000] [--solves 500] [--frames 20]

Rows: simulation steps per second of the UR5e (sct's URDF) + a table + 10 boxes, against the
same boxes with pybullet_data's Franka Panda and with no arm; milliseconds per IK solve (TCP
position, tool down) with ``ur_analytic_ik`` (sct's ``UR5e.solve``: all solutions, the nearest to
the seed with whole turns unwrapped; and the library's ``closest`` call alone) against pybullet's
``calculateInverseKinematics`` (100 iterations) on the same UR5e URDF and on the Panda, with the
share of solves that land within 1 mm; ms per
camera frame (``ER_TINY_RENDERER``) at 320x240 and 640x480; and the wall time of a 20-action
Blocksworld plan (10 blocks: five stacked and unstacked again) through the backend without
perception, with the rule perception after every step, and with perception and ``record`` (PNG
frames at 320x240, one every 4 path points, and an MP4).  Needs the ``robot`` extra.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

from harness import fmt_s, print_table, ratio
from sct_pddl import parse_problem
from sct_pybullet import Box, Camera, Sim
from sct_pybullet.urdf import TCP_OFFSET
from ur_analytic_ik import ur5e

from sct_sdk import Sct, Task
from sct_sdk.suites import domain_text

BLOCKS = 10
SCENE = """[bodies.t1]
role = "fixture"
xyz = [0.45, 0.0, 0.01]
size = [0.36, 0.6, 0.02]
"""


def cell_with_boxes(arm: str | None) -> Sim:
    """A sim with the arm (``None``: an empty arm-less world is not a ``Sim``: the Panda stands in
    and is removed), a table and 10 boxes, two of them stacked."""
    sim = Sim(arm or "ur5e")
    if arm is None:
        sim.client.removeBody(sim.arm.body)
    sim.add_box(Box("table", (0.45, 0.0, 0.01), (0.36, 0.6, 0.02), movable=False))
    for i in range(BLOCKS):
        x, y = 0.35 + 0.1 * (i % 3), -0.2 + 0.1 * (i // 3)
        z = 0.04 if i < BLOCKS - 1 else 0.08
        sim.add_box(Box(f"b{i}", (x, y, z) if i < BLOCKS - 1 else (0.35, -0.2, z), (0.04, 0.04, 0.04)))
    if arm is not None:
        sim.home((0.3, 0.0, 0.3))
    sim.step(60)
    return sim


def steps_per_second(arm: str | None, steps: int) -> float:
    sim = cell_with_boxes(arm)
    try:
        start = time.perf_counter()
        sim.step(steps)
        return steps / (time.perf_counter() - start)
    finally:
        sim.close()


def ik_timings(arm: str, solver: str, solves: int) -> tuple[float, float]:
    """Median seconds per solve and the share within 1 mm, over ``solves`` random targets."""
    sim = cell_with_boxes(arm)
    try:
        rng = np.random.default_rng(0)
        targets = rng.uniform((0.25, -0.35, 0.05), (0.65, 0.35, 0.45), (solves, 3))
        seed = sim.arm.joint_values()
        client, a = sim.client, sim.arm
        down = client.getQuaternionFromEuler((np.pi, 0.0, 0.0 if arm == "ur5e" else np.pi / 2))
        times, hits = [], 0
        tcp = np.eye(4)
        tcp[2, 3] = TCP_OFFSET
        for target in targets:
            if solver == "analytic":
                start = time.perf_counter()
                q = a.solve(target, seed)
                times.append(time.perf_counter() - start)
            elif solver == "library":
                pose = np.eye(4)
                pose[:3, :3], pose[:3, 3] = a.rotation, target
                start = time.perf_counter()
                found = ur5e.inverse_kinematics_closest_with_tcp(pose, tcp, *map(float, seed))
                times.append(time.perf_counter() - start)
                q = found[0] if found else None
            else:
                start = time.perf_counter()
                q = client.calculateInverseKinematics(a.body, a.tcp_link, target.tolist(), down,
                                                      maxNumIterations=100, residualThreshold=1e-5)
                times.append(time.perf_counter() - start)
                q = np.array(q[:len(a.joints)])
            if q is not None:
                a.set_joints(q)
                hits += np.linalg.norm(a.tcp() - target) <= 1e-3
                a.set_joints(seed)
        return statistics.median(times), hits / solves
    finally:
        sim.close()


def frame_seconds(size: tuple[int, int], frames: int) -> float:
    sim = cell_with_boxes("ur5e")
    try:
        camera = Camera(sim.client, size)
        camera.frame()
        start = time.perf_counter()
        for _ in range(frames):
            camera.frame()
        return (time.perf_counter() - start) / frames
    finally:
        sim.close()


def twenty_actions(sct: Sct) -> tuple[Task, object]:
    """10 blocks on a table; b1 onto b2, b3 onto b4, ..., then each taken off and put down: 20 actions."""
    domain = sct.parse_domain(domain_text(sct, "blocksworld.pddl"))
    names = [f"b{i}" for i in range(1, BLOCKS + 1)]
    init = " ".join(f"(obj {b}) (on-table {b} t1) (top {b})" for b in names)
    problem = parse_problem(f"""(define (problem twenty) (:domain blocksworld) (:objects {' '.join(names)} t1 r0)
        (:init (table t1) (robot r0) (hand_free r0) {init}) (:goal (and (on-table b1 t1))))""", domain)
    task = Task(domain, problem)
    pairs = [(names[i], names[i + 1]) for i in range(0, BLOCKS, 2)]
    lines = [f"(pick-up {a} t1 r0)\n(stack {a} {b} r0)" for a, b in pairs]
    lines += [f"(unstack {a} {b} r0)\n(put-down {a} t1 r0)" for a, b in pairs]
    return task, sct.parse_plan("\n".join(lines), task)


def plan_seconds(sct: Sct, **options) -> tuple[float, dict]:
    task, plan = twenty_actions(sct)
    with tempfile.TemporaryDirectory() as folder:
        scene = Path(folder) / "scene.toml"
        scene.write_text(SCENE, encoding="utf-8")
        if options.pop("record", False):
            options["record"] = Path(folder) / "rec"
        start = time.perf_counter()
        report = sct.robot_backends.get("pybullet").execute(task, plan, scene=scene, **options)
        seconds = time.perf_counter() - start
    assert report.ok and report.completed == 20, report.message
    return seconds, report.data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--solves", type=int, default=500)
    parser.add_argument("--frames", type=int, default=20)
    args = parser.parse_args()

    ur5e, panda, bare = (steps_per_second(a, args.steps) for a in ("ur5e", "panda", None))
    print_table(f"simulation steps per second: table + {BLOCKS} boxes, {args.steps} steps of 1/240 s",
                ["world", "steps/s", "x real time", "/ no arm"],
                [[label, f"{v:,.0f}", f"{v / 240:.1f}x", f"{v / bare:.2f}x"]
                 for label, v in (("UR5e (sct's URDF)", ur5e), ("Franka Panda (pybullet_data)", panda),
                                  ("no arm", bare))])

    analytic = ik_timings("ur5e", "analytic", args.solves)
    rows = [["UR5e.solve: ur_analytic_ik, all 8 solutions, nearest unwrapped", fmt_s(analytic[0]),
             f"{analytic[1]:.0%}", "1.0x"]]
    for label, arm, solver in (("ur_analytic_ik inverse_kinematics_closest_with_tcp alone", "ur5e", "library"),
                               ("calculateInverseKinematics (UR5e URDF)", "ur5e", "pybullet"),
                               ("calculateInverseKinematics (Panda)", "panda", "pybullet")):
        seconds, share = ik_timings(arm, solver, args.solves)
        rows.append([label, fmt_s(seconds), f"{share:.0%}", ratio(seconds, analytic[0])])
    print_table(f"IK: {args.solves} random TCP positions, tool down (median per solve; ratio: the row's time "
                "over UR5e.solve's)", ["solver", "per solve", "within 1 mm", "/ UR5e.solve"], rows)

    small, large = frame_seconds((320, 240), args.frames), frame_seconds((640, 480), args.frames)
    print_table(f"camera frames (ER_TINY_RENDERER, arm + table + {BLOCKS} boxes, {args.frames} frames)",
                ["size", "per frame", "/ 320x240"],
                [["320x240", fmt_s(small), "1.00x"], ["640x480", fmt_s(large), f"{large / small:.2f}x"]])

    sct = Sct()
    plain, data = plan_seconds(sct, perceive=False)
    perceived, pdata = plan_seconds(sct)
    recorded, rdata = plan_seconds(sct, record=True)
    rows = []
    for label, seconds, d in (("no perception, no recording", plain, data),
                              ("rule perception after every step", perceived, pdata),
                              ("perception + recording (320x240 PNG + MP4)", recorded, rdata)):
        frames = len(d.get("frames", []))
        rows.append([label, fmt_s(seconds), fmt_s(seconds / 20), f"{d['sim_steps']:,}", str(frames),
                     f"{seconds / plain:.2f}x"])
    print_table("a 20-action Blocksworld plan (10 blocks) through the pybullet backend, UR5e",
                ["run", "wall", "per action", "sim steps", "frames", "/ plain"], rows)


if __name__ == "__main__":
    main()

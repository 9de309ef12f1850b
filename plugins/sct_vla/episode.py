"""A plan run by a policy on the simulator, step by step: each step's text, the camera image and
the robot state go to the policy, each chunk it returns is checked and run, and the state is
perceived after every chunk until it is the one the plan predicts or the step's chunk budget is
spent.  The first failure (a chunk refused, the policy's error, a lost connection, a budget
spent) ends the run with a report naming the step."""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from sct_pybullet import Camera, atoms_text
from sct_robot import RuleThresholds

from sct_sdk.components import ExecutionReport

from .chunks import ChunkError, ChunkLimits, checked_chunk, policy_observation
from .client import PolicyClient, PolicyError

if TYPE_CHECKING:
    from sct_pybullet import Cell, Recorder
    from sct_robot import StepMotion

    from .motion import SimArm

#: a recorded frame every this many path points (4 points: 2 cm of TCP travel)
FRAME_EVERY = 4


@dataclass(frozen=True)
class EpisodeSettings:
    """How a plan is run: chunks per step, their limits, the perception, and the observation's
    wire keys (``tcp_key``: the TCP position, or ``None``)."""

    limits: ChunkLimits
    chunk_budget: int = 8
    perceive: bool = True
    thresholds: RuleThresholds = field(default_factory=RuleThresholds)
    image_key: str = "observation/image"
    image_size: tuple[int, int] = (224, 224)
    tcp_key: str | None = "observation/tcp"


class Episode:
    """One run of ``motions`` (the plan's ``plan_motions``) by ``arm`` (in its cell) with ``policy``."""

    def __init__(self, arm: SimArm, motions: Sequence[StepMotion], policy: PolicyClient, settings: EpisodeSettings,
                 recorder: Recorder | None = None) -> None:
        cell = arm.cell
        self.arm, self.cell, self.motions, self.policy, self.settings = arm, cell, motions, policy, settings
        self.camera = Camera(cell.sim.client, settings.image_size, target=view_target(cell))
        self.recorder, self.points = recorder, 0
        self.data: dict[str, Any] = {"steps": [], "chunks": []}

    def run(self) -> ExecutionReport:
        """Every step in turn; the report of the first failure, or of the whole plan."""
        start, total = time.perf_counter(), len(self.motions)
        expected, completed, stop = self.cell.world, 0, None
        for motion in self.motions:
            expected = motion.world_after
            stop = self._step(motion)
            if stop is not None:
                break
            completed = motion.index
        self._frame()
        self.data["final_state"] = atoms_text(self.cell.perceive(expected, self.settings.thresholds))
        self.data["world"] = self.cell.world_now(expected)
        self.data.update(sim_steps=self.cell.sim.steps, seconds=round(time.perf_counter() - start, 4))
        if stop is None:
            return ExecutionReport(total, total, True, f"executed {total} steps with the policy at {self.policy.url}",
                                   self.data)
        return ExecutionReport(completed, total, False, stop, self.data)

    def _step(self, motion: StepMotion) -> str | None:
        """Chunks for ``motion`` until its state is perceived; the message where the run must stop."""
        began, name = time.perf_counter(), f"step {motion.index} {motion.action}"
        budget = self.settings.chunk_budget
        for count in range(1, budget + 1):
            try:
                output = self.policy.infer(self._observation(motion.action))
                chunk = checked_chunk(output, self.arm.tcp(), self.settings.limits)
                paths = self.arm.solve(chunk)
            except PolicyError as exc:
                return self._stop(motion, count, began, str(exc))
            except ChunkError as exc:
                return self._stop(motion, count, began, f"chunk {count} refused, nothing of it moved: {exc}")
            self.arm.run(chunk, paths, self._each)
            if self.settings.perceive:
                state = self.cell.perceive(motion.world_after, self.settings.thresholds)
                if state == motion.predicted:
                    self._done(motion, count, began)
                    return None
        self._done(motion, budget, began)
        if not self.settings.perceive:
            return None
        missing, unexpected = motion.predicted - state, state - motion.predicted
        self.data["mismatch"] = {"step": motion.index, "action": motion.action,
                                 "missing": atoms_text(missing), "unexpected": atoms_text(unexpected)}
        parts = [f"missing {' '.join(atoms_text(missing))}"] if missing else []
        parts += [f"unexpected {' '.join(atoms_text(unexpected))}"] if unexpected else []
        return f"{name}: the predicted state was not perceived after {budget} chunks ({'; '.join(parts)})"

    def _observation(self, prompt: str) -> dict[str, Any]:
        image = self.camera.frame()
        observation = policy_observation(prompt, self.arm.state(), {self.settings.image_key: image})
        if self.settings.tcp_key is not None:
            observation[self.settings.tcp_key] = np.asarray(self.arm.tcp(), dtype=np.float32)
        if self.recorder is not None:
            self.recorder.add(image)
        return observation

    def _each(self) -> None:
        self.points += 1
        if self.points % FRAME_EVERY == 0:
            self._frame()

    def _frame(self) -> None:
        if self.recorder is not None:
            self.recorder.add(self.camera.frame())

    def _done(self, motion: StepMotion, chunks: int, began: float) -> None:
        self.data["chunks"].append(chunks)
        self.data["steps"].append({"step": motion.index, "chunks": chunks,
                                   "seconds": round(time.perf_counter() - began, 4)})

    def _stop(self, motion: StepMotion, chunk: int, began: float, reason: str) -> str:
        """The message of chunk ``chunk`` of ``motion`` not run (the step's chunks before it did)."""
        self._done(motion, chunk - 1, began)
        self.data["failure"] = {"step": motion.index, "action": motion.action, "chunk": chunk, "reason": reason}
        return f"step {motion.index} {motion.action}: {reason}"


def view_target(cell: Cell) -> tuple[float, float, float]:
    """The middle of the bodies and the TCP's home: what the camera looks at."""
    points = [*cell.world.poses.values(), cell.world.tcp]
    return tuple(sum(p[i] for p in points) / len(points) for i in range(3))  # type: ignore[return-value]


"""The ``pybullet`` robot backend and perception backend: plans executed on a simulated UR5e (or
Panda), the state after each step perceived from the simulator by the ``rule`` perception and
compared with the state the plan predicts.

Heavy modules (pybullet, numpy) load on the first call, never when the plugin loads.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

from sct_robot import PerceptionNoise, RuleThresholds

from sct_sdk.components import ExecutionReport, check_options
from sct_sdk.model import Plan, State, Task

if TYPE_CHECKING:
    from sct_sdk import Sct

    from .cell import Cell

#: a frame every this many path points (4 points: 2 cm of TCP travel)
FRAME_EVERY = 4
FRAME_SIZE = (320, 240)
EXECUTE_OPTIONS = ("scene", "world", "arm", "perceive", "thresholds", "noise", "record", "video", "frame_size",
                   "frame_every", "cell", "dry_run")
RENDER_OPTIONS = ("scene", "world", "arm", "frame_size")


def _noise(value: Any) -> PerceptionNoise | None:
    """The ``noise`` option: ``PerceptionNoise``, its text (``"drop=0.1,seed=3"``), or ``None``."""
    return PerceptionNoise.parse(value) if isinstance(value, str) else value


def atoms_text(state: State) -> list[str]:
    """The atoms of ``state`` as sorted PDDL text."""
    return sorted(str(atom) for atom in state)


class PyBulletBackend:
    """The ``pybullet`` robot backend.  Options:

    ``scene`` (a scene file or a ``Scene``; default: the domain's built-in scene), ``world`` (the
    ``World`` the bodies start in, e.g. the true one when ``task`` holds a perceived state;
    default: ``task``'s initial atoms laid out), ``arm`` (``ur5e`` or ``panda``; default: the
    scene's), ``perceive`` (default true: perceive after every step and stop at the first
    mismatch), ``thresholds`` and ``noise`` (of the rule perception), ``record`` (a folder for PNG
    frames and a video), ``video`` (``mp4`` or ``gif``), ``frame_size`` ((w, h)), ``frame_every``
    (path points per frame), ``cell`` (a ``Cell`` to run in, kept open; default: a new one, closed
    after), ``dry_run`` (check everything, list the waypoints in ``data["motions"]``, move nothing).

    The whole plan is checked first (``plan_motions`` with this arm's IK, then every straight line
    solved into joints): a step no skill can do, an unknown object, an unreachable pose or a target
    outside the workspace is a ``SkillError`` naming the step, with nothing moved.  A perceived
    state other than the predicted one ends the run: ``ok=False``, ``completed`` the steps before
    it, ``data["mismatch"] = {"step", "action", "missing", "unexpected"}``.  ``data`` also holds
    ``final_state`` (the perceived atoms at the end, noise-free), ``world`` (the simulator's
    ``World`` at the end), ``steps`` (per-step seconds of motion and of perception),
    ``sim_steps``, ``seconds``, and ``frames`` / ``video`` when recording."""

    name = "pybullet"

    def __init__(self, sct: Sct) -> None:
        self.sct = sct

    def execute(self, task: Task, plan: Plan, **options: Any) -> ExecutionReport:
        check_options("pybullet robot backend", options, EXECUTE_OPTIONS)
        from .cell import Cell

        with Cell.given(task, options) as cell:
            return self._run(cell, plan, options)

    def render(self, task: Task, **options: Any) -> Any:
        """A camera image (``(h, w, 3)`` uint8) of ``task``'s scene with the bodies at ``world``
        (default: the initial atoms laid out).  Options: ``scene``, ``world``, ``arm``, ``frame_size``."""
        check_options("pybullet backend's render", options, RENDER_OPTIONS)
        from .camera import Camera
        from .cell import Cell

        with Cell.given(task, options) as cell:
            return Camera(cell.sim.client, options.get("frame_size", FRAME_SIZE), target=_view_target(cell)).frame()

    def _run(self, cell: Cell, plan: Plan, options: dict[str, Any]) -> ExecutionReport:
        from sct_robot import describe, plan_motions

        from .camera import Camera
        from .recorder import Recorder

        start = time.perf_counter()
        task, perceive = cell.task, options.get("perceive", True)
        thresholds, noise = RuleThresholds.of(options.get("thresholds")), _noise(options.get("noise"))
        motions = plan_motions(task, plan, cell.scene, world=cell.world, reachable=cell.reachable)
        segments = cell.segments(motions)
        if options.get("dry_run"):
            lines = describe(motions)
            return ExecutionReport(0, len(motions), True, f"dry run: {len(motions)} steps, {len(lines)} waypoints "
                                   "checked and solved into joint paths; nothing moved",
                                   {"dry_run": True, "motions": lines})
        recorder = camera = None
        if options.get("record") is not None:
            recorder = Recorder(options["record"], options.get("video", "mp4"))
            camera = Camera(cell.sim.client, options.get("frame_size", FRAME_SIZE), target=_view_target(cell))
            recorder.add(camera.frame())
        every, points = int(options.get("frame_every", FRAME_EVERY)), [0]

        def each() -> None:
            points[0] += 1
            if recorder is not None and points[0] % every == 0:
                recorder.add(camera.frame())

        data: dict[str, Any] = {"steps": []}
        completed, ok, message, expected = 0, True, f"executed {len(motions)} steps", cell.world
        try:
            for motion, pieces in zip(motions, segments):
                began = time.perf_counter()
                cell.run(pieces, each)
                moved = time.perf_counter()
                expected = motion.world_after
                timing = {"step": motion.index, "motion_s": round(moved - began, 4)}
                if perceive:
                    state = cell.perceive(expected, thresholds, noise, trial=motion.index)
                    timing["perception_s"] = round(time.perf_counter() - moved, 4)
                    missing, unexpected = motion.predicted - state, state - motion.predicted
                    if missing or unexpected:
                        data["steps"].append(timing)
                        data["mismatch"] = {"step": motion.index, "action": motion.action,
                                            "missing": atoms_text(missing), "unexpected": atoms_text(unexpected)}
                        ok = False
                        message = (f"step {motion.index} {motion.action}: the perceived state differs from the "
                                   f"predicted one ({_differences(missing, unexpected)})")
                        break
                data["steps"].append(timing)
                completed = motion.index
        finally:
            if recorder is not None:
                recorder.add(camera.frame())
                video = recorder.finish()
                data.update(frames=[str(p) for p in recorder.frames], video=str(video))
        data["final_state"] = atoms_text(cell.perceive(expected, thresholds))
        data["world"] = cell.world_now(expected)
        data.update(sim_steps=cell.sim.steps, seconds=round(time.perf_counter() - start, 4))
        return ExecutionReport(completed, len(motions), ok, message, data)


def _differences(missing: State, unexpected: State) -> str:
    parts = []
    if missing:
        parts.append("missing " + " ".join(atoms_text(missing)))
    if unexpected:
        parts.append("unexpected " + " ".join(atoms_text(unexpected)))
    return "; ".join(parts)


def _view_target(cell: Cell) -> tuple[float, float, float]:
    """The middle of the bodies and the TCP's home: what the camera looks at."""
    points = [*cell.world.poses.values(), cell.world.tcp]
    return tuple(sum(p[i] for p in points) / len(points) for i in range(3))  # type: ignore[return-value]


class PyBulletPerception:
    """The ``pybullet`` perception backend: the task's scene built in the simulator (the bodies
    at ``world``, default: the initial atoms laid out), let settle, and read by the ``rule``
    perception.  Options: ``scene``, ``world``, ``arm``, ``thresholds``, ``noise``, ``trial``,
    ``cell`` (a ``Cell`` to read instead of a new one)."""

    name = "pybullet"
    OPTIONS = ("scene", "world", "arm", "thresholds", "noise", "trial", "cell")

    def __init__(self, sct: Sct) -> None:
        self.sct = sct

    def perceive(self, task: Task, **options: Any) -> State:
        check_options("pybullet perception backend", options, self.OPTIONS)
        from .cell import Cell

        with Cell.given(task, options) as cell:
            return cell.perceive(None, RuleThresholds.of(options.get("thresholds")), _noise(options.get("noise")),
                                 int(options.get("trial", 0)))

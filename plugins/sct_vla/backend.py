"""The ``vla`` robot backend: a plan executed by a VLA policy (pi0 and kin, paper .tex 1460-1465)
on the PyBullet simulator, step by step, each step ending once its effects are perceived.

Heavy modules (pybullet, numpy, websockets) load on the first call, never when the plugin loads.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sct_sdk.components import ExecutionReport, check_options
from sct_sdk.errors import SctError
from sct_sdk.model import Plan, Task

if TYPE_CHECKING:
    from sct_pybullet import Cell
    from sct_robot import Scene

    from sct_sdk import Sct

    from .chunks import ChunkLimits

EXECUTE_OPTIONS = ("url", "scene", "world", "arm", "cell", "chunk_budget", "limits", "turn_tolerance", "timeout_s",
                   "connect_timeout_s", "api_key", "image_key", "image_size", "tcp_key", "perceive", "thresholds",
                   "record", "video", "dry_run")


def _number(options: dict[str, Any], name: str, default: float, low: float, integer: bool = False) -> Any:
    """Option ``name``: a number (an integer where ``integer``) of at least ``low``, or an ``SctError``."""
    value = options.get(name, default)
    kinds = (int,) if integer else (int, float)
    if isinstance(value, bool) or not isinstance(value, kinds) or value < low:
        raise SctError(f"the vla robot backend's {name} {value!r}: give {'an integer' if integer else 'a number'} "
                       f"of at least {low:g}")
    return value


def _limits(value: Any, scene: Scene) -> ChunkLimits:
    """The ``limits`` option: ``ChunkLimits``, or a mapping of its fields; the workspace defaults to the scene's."""
    from .chunks import ChunkLimits

    if isinstance(value, ChunkLimits):
        return value
    fields = {"workspace_low": tuple(scene.workspace.low), "workspace_high": tuple(scene.workspace.high),
              **(value or {})}
    try:
        return ChunkLimits(**fields)
    except TypeError:
        raise SctError(f"the vla robot backend's limits {value!r}: fields of ChunkLimits (max_step_m, max_step_rad, "
                       "workspace_low, workspace_high, max_rows)") from None


class VlaBackend:
    """The ``vla`` robot backend (docs/robot.md, "The `vla` robot backend").  Options:

    ``url`` (the openpi policy server, ``ws://host:port``; required unless ``dry_run``),
    ``scene``, ``world``, ``arm``, ``cell`` (as the ``pybullet`` backend's), ``chunk_budget``
    (chunks per step, default 8), ``limits`` (``ChunkLimits`` or its fields; the workspace
    defaults to the scene's), ``turn_tolerance`` (rad, default 0.05: a row's rotation the
    executor ignores, a larger one refuses the chunk), ``timeout_s`` (the longest wait for one
    reply, default 30), ``connect_timeout_s`` (default 10), ``api_key``, ``image_key`` (default
    ``observation/image``), ``image_size`` ((w, h), default (224, 224)), ``tcp_key`` (the TCP
    position's key, default ``observation/tcp``; ``None`` sends none), ``perceive`` (default
    true; false: every step runs its whole budget), ``thresholds`` (of the rule perception),
    ``record`` (a folder for the frames and a video), ``video`` (``mp4`` or ``gif``),
    ``dry_run`` (check the plan, connect to nothing).

    The whole plan is checked before anything connects (``plan_motions`` with this arm's IK): a
    bad plan is a ``SkillError`` naming the step.  A server that cannot be reached is a
    ``PolicyError``.  From the first step on, a chunk refused, the server's error, a lost
    connection, a time-out or a chunk budget spent ends the run: ``ok=False``, ``completed`` the
    steps before it, the message naming the step; ``data["failure"]`` (``step``, ``action``,
    ``chunk``, ``reason``) or ``data["mismatch"]`` (``step``, ``action``, ``missing``,
    ``unexpected``).  ``data`` also holds ``chunks`` (per step), ``steps``, ``final_state``,
    ``world``, ``policy`` (the server's metadata), ``sim_steps``, ``seconds``, and ``frames`` /
    ``video`` when recording."""

    name = "vla"

    def __init__(self, sct: Sct) -> None:
        self.sct = sct

    def execute(self, task: Task, plan: Plan, **options: Any) -> ExecutionReport:
        check_options("vla robot backend", options, EXECUTE_OPTIONS)
        from sct_pybullet import Cell

        with Cell.given(task, options) as cell:
            return self._run(cell, plan, options)

    def _run(self, cell: Cell, plan: Plan, options: dict[str, Any]) -> ExecutionReport:
        from sct_pybullet import Recorder
        from sct_robot import RuleThresholds, describe, plan_motions

        from .client import PolicyClient
        from .episode import Episode, EpisodeSettings
        from .motion import SimArm

        settings = EpisodeSettings(
            limits=_limits(options.get("limits"), cell.scene),
            chunk_budget=_number(options, "chunk_budget", 8, 1, integer=True),
            perceive=bool(options.get("perceive", True)),
            thresholds=RuleThresholds.of(options.get("thresholds")),
            image_key=str(options.get("image_key", "observation/image")),
            image_size=tuple(int(v) for v in options.get("image_size", (224, 224))),  # type: ignore[arg-type]
            tcp_key=options.get("tcp_key", "observation/tcp"))
        arm = SimArm(cell, float(_number(options, "turn_tolerance", 0.05, 0.0)))
        timeout_s = float(_number(options, "timeout_s", 30.0, 0.001))
        connect_timeout_s = float(_number(options, "connect_timeout_s", 10.0, 0.0))
        motions = plan_motions(cell.task, plan, cell.scene, world=cell.world, reachable=cell.reachable)
        if options.get("dry_run"):
            lines = describe(motions)
            return ExecutionReport(0, len(motions), True, f"dry run: {len(motions)} steps checked ({len(lines)} "
                                   "waypoints); connected to no policy, nothing moved",
                                   {"dry_run": True, "motions": lines})
        url = options.get("url")
        if not url:
            raise SctError("the vla robot backend needs the policy server's address: url=ws://HOST:PORT "
                           "(or dry_run=True)")
        recorder = Recorder(options["record"], options.get("video", "mp4")) if options.get("record") else None
        with PolicyClient(str(url), connect_timeout_s=connect_timeout_s, timeout_s=timeout_s,
                          api_key=options.get("api_key")) as policy:
            episode = Episode(arm, motions, policy, settings, recorder)
            episode.data["policy"] = policy.metadata
            try:
                report = episode.run()
            finally:
                if recorder is not None:
                    video = recorder.finish()
                    episode.data.update(frames=[str(p) for p in recorder.frames], video=str(video))
        return report

"""The ``ur5e`` robot backend: a plan's skills on a UR5e with a Robotiq gripper, over ur-rtde.

Options: ``host`` (the arm's address; required unless ``dry_run``), ``mode`` (``movel``, the
default: ur-rtde's ``RTDEControlInterface.moveL``; or ``registers``: the register-mode program,
``sct_ur.register_program()``), ``speed`` (m/s, default 0.1, at most 1.0), ``acceleration``
(m/s^2, default 0.5, at most 2.5), ``timeout_s`` (of each motion; default twice its expected
duration plus 2 s), ``scene`` (a scene file or an ``sct_robot.Scene``; default: the domain's),
``tcp_z`` (flange to TCP, m; default a Robotiq 2F-85's), ``frequency`` (RTDE Hz, default 125),
``dry_run`` (check every motion and list it in ``data["motions"]``, one line each, and in
``data["waypoints"]``, one row each; connect to nothing).  ``perceive`` is accepted and has no
effect: the backend has no camera (``sct robot execute`` passes it to every backend).

The whole plan is checked before anything connects (``plan_motions`` with this arm's inverse
kinematics): a step no skill can do, an unknown object, an unreachable pose or a target outside
the workspace raises a ``SkillError`` naming the step.  Options out of range, an arm that cannot
be reached or is not at the plan's start raise a ``UrError``.  From the first step on, a
failure ends the run with ``ok=False`` and the message naming the step (see ``run_motions``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from sct_sdk.components import ExecutionReport, check_options
from sct_sdk.errors import SctError
from sct_sdk.model import Plan, Task

from .kinematics import ROBOTIQ_2F85_TCP_Z, reachable
from .limits import MotionLimits

if TYPE_CHECKING:
    from collections.abc import Sequence

    from sct_robot import StepMotion

    from sct_sdk import Sct

EXECUTE_OPTIONS = ("host", "mode", "speed", "acceleration", "timeout_s", "scene", "tcp_z", "frequency", "dry_run",
                   "perceive")
MODES = ("movel", "registers")
#: the ranges of the numeric options besides the motion limits
RANGES = {"tcp_z": (0.0, 0.5), "frequency": (1.0, 500.0)}


def _number(options: dict[str, Any], name: str, default: float) -> float:
    """Option ``name`` as a number within ``RANGES[name]``, or an ``SctError``."""
    value = options.get(name, default)
    low, high = RANGES[name]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not low <= value <= high:
        raise SctError(f"the ur5e robot backend's {name} {value!r}: give a number from {low:g} to {high:g}")
    return float(value)


def motion_rows(motions: Sequence[StepMotion]) -> list[dict[str, Any]]:
    """Every waypoint of ``motions`` as a plain row (``step``, ``action``, ``kind``, ``xyz``, ``body``)."""
    return [{"step": m.index, "action": m.action, "kind": p.kind, "xyz": list(p.xyz) if p.xyz else None,
             "body": p.body} for m in motions for p in m.waypoints]


class Ur5eBackend:
    """The ``ur5e`` robot backend (see the module docstring)."""

    name = "ur5e"

    def __init__(self, sct: Sct | None = None) -> None:
        self.sct = sct

    def execute(self, task: Task, plan: Plan, **options: Any) -> ExecutionReport:
        check_options("ur5e robot backend", options, EXECUTE_OPTIONS)
        mode = options.get("mode", "movel")
        if mode not in MODES:
            raise SctError(f"the ur5e robot backend's mode {mode!r}: use one of {', '.join(MODES)}")
        limits = MotionLimits(options.get("speed", MotionLimits.speed),
                              options.get("acceleration", MotionLimits.acceleration), options.get("timeout_s"))
        from sct_robot import Scene, describe, plan_motions

        scene = options.get("scene")
        scene = scene if isinstance(scene, Scene) else Scene.for_task(task, scene)
        tcp_z, frequency = _number(options, "tcp_z", ROBOTIQ_2F85_TCP_Z), _number(options, "frequency", 125.0)
        motions = plan_motions(task, plan, scene, reachable=lambda xyz: reachable(xyz, tcp_z))
        if options.get("dry_run"):
            lines = describe(motions)
            return ExecutionReport(0, len(motions), True,
                                   f"dry run: {len(motions)} steps, {len(lines)} waypoints checked; nothing was sent",
                                   {"dry_run": True, "motions": lines, "waypoints": motion_rows(motions)})
        host = options.get("host")
        if not host:
            raise SctError("the ur5e robot backend needs the arm's address: host=IP (or dry_run=True)")
        from .run import run_motions

        return run_motions(motions, scene, host=str(host), mode=mode, limits=limits,
                           frequency=frequency, tcp_z=tcp_z)

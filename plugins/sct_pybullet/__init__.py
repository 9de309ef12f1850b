"""The ``pybullet`` robot backend (issue 12): plans run on a simulated UR5e (a URDF from UR's DH
parameters, IK by ``ur_analytic_ik``) or a Franka Panda, in one ``BulletClient(pybullet.DIRECT)``
per cell; the state after each step perceived from the simulator by the ``rule`` perception of
``sct_robot`` and compared with the prediction; ``record`` writes PNG frames and a video
(docs/robot-pybullet.md).

Needs the ``robot`` extra (``pip install 'sct[robot]'``: pybullet, pillow, imageio-ffmpeg,
ur-analytic-ik).  Names load on first use: importing this package loads no simulator.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

_EXPORTS = {
    "PyBulletBackend": "backend", "PyBulletPerception": "backend", "atoms_text": "backend",
    "Cell": "cell", "Segment": "cell", "Sim": "sim", "Box": "sim", "ReachError": "sim",
    "Arm": "arms", "UR5e": "arms", "Panda": "arms", "TOOL_DOWN": "arms", "load_arm": "arms",
    "Camera": "camera", "Recorder": "recorder", "ur5e_urdf": "urdf", "ur5e_urdf_path": "urdf",
}

__all__ = ["TOOL_DOWN", "Arm", "Box", "Camera", "Cell", "Panda", "PyBulletBackend", "PyBulletPerception",
           "ReachError", "Recorder", "Segment", "Sim", "UR5e", "atoms_text", "load_arm", "ur5e_urdf", "ur5e_urdf_path"]

if TYPE_CHECKING:
    from .arms import TOOL_DOWN, Arm, Panda, UR5e, load_arm
    from .backend import PyBulletBackend, PyBulletPerception, atoms_text
    from .camera import Camera
    from .cell import Cell, Segment
    from .recorder import Recorder
    from .sim import Box, ReachError, Sim
    from .urdf import ur5e_urdf, ur5e_urdf_path


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
    raise AttributeError(f"module 'sct_pybullet' has no attribute '{name}'")

"""The UR5e as a URDF, written from UR's published DH parameters (pybullet_data has none).

Each joint ``i`` sits at ``Tx(a[i-1]) Rx(alpha[i-1]) Tz(d[i])`` from the link before it and turns
about its own z, so the chain is the DH chain and ``tool0`` is the DH flange frame (the frame of
``ur_analytic_ik.ur5e.forward_kinematics``).  Masses are UR's; inertias are those of the links'
cylinders; the collision geometry is cylinders and boxes.  A simple parallel gripper hangs from
``tool0``: a palm, two prismatic fingers closing along the tool x and the ``tcp`` frame ``TCP_OFFSET`` m down the tool axis.
"""

from __future__ import annotations

import hashlib
import math
import tempfile
from pathlib import Path

#: UR5e DH parameters (https://www.universal-robots.com/articles/ur/application-installation/dh-parameters-for-calculations-of-kinematics-and-dynamics/)
D = (0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996)
A = (0.0, -0.425, -0.3922, 0.0, 0.0, 0.0)
ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
#: link masses (kg), UR's published values
MASSES = (3.761, 8.058, 2.846, 1.37, 1.3, 0.365)
JOINTS = ("shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
          "wrist_1_joint", "wrist_2_joint", "wrist_3_joint")
LINKS = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link")
#: joint limits (rad): +-2 pi, the elbow +-pi
LIMITS = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)
#: tool0 to the TCP, along the tool z (m)
TCP_OFFSET = 0.15
#: the fingers' travel each (m): fully open is 2 x this
FINGER_TRAVEL = 0.045
FINGER_JOINTS = ("left_finger_joint", "right_finger_joint")

#: (radius, length, xyz, rpy) of each link's cylinder, in the link's frame
_SHAPES = (
    (0.06, 0.15, (0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)),          # shoulder: around joint 2
    (0.055, 0.425, (-0.2125, 0.0, 0.138), (0.0, math.pi / 2, 0.0)),   # upper arm along -x
    (0.045, 0.3922, (-0.1961, 0.0, 0.007), (0.0, math.pi / 2, 0.0)),  # forearm along -x
    (0.04, 0.11, (0.0, 0.0, 0.0), (math.pi / 2, 0.0, 0.0)),           # wrist 1: around joint 5
    (0.04, 0.11, (0.0, 0.0, 0.0), (-math.pi / 2, 0.0, 0.0)),          # wrist 2: around joint 6
    (0.04, 0.04, (0.0, 0.0, -0.02), (0.0, 0.0, 0.0)),                 # wrist 3: the flange
)


def _v(values) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def _inertial(mass: float, radius: float, length: float, xyz, rpy) -> str:
    side = mass * (3 * radius ** 2 + length ** 2) / 12
    axial = mass * radius ** 2 / 2
    return (f'<inertial><origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/><mass value="{mass}"/>'
            f'<inertia ixx="{side:.6g}" iyy="{side:.6g}" izz="{axial:.6g}" ixy="0" ixz="0" iyz="0"/></inertial>')


def _geometry(shape: str, xyz, rpy, rgba: str) -> str:
    origin = f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/>'
    return (f'<visual>{origin}<geometry>{shape}</geometry><material name="m{rgba.replace(" ", "_")}">'
            f'<color rgba="{rgba}"/></material></visual><collision>{origin}<geometry>{shape}</geometry></collision>')


def _cylinder_link(name: str, mass: float, radius: float, length: float, xyz, rpy, rgba: str) -> str:
    shape = f'<cylinder radius="{radius}" length="{length}"/>'
    return f'<link name="{name}">{_inertial(mass, radius, length, xyz, rpy)}{_geometry(shape, xyz, rpy, rgba)}</link>'


def _box_link(name: str, mass: float, size, xyz, rgba: str) -> str:
    inertia = [mass * (size[(i + 1) % 3] ** 2 + size[(i + 2) % 3] ** 2) / 12 for i in range(3)]
    inertial = (f'<inertial><origin xyz="{_v(xyz)}"/><mass value="{mass}"/><inertia ixx="{inertia[0]:.6g}" '
                f'iyy="{inertia[1]:.6g}" izz="{inertia[2]:.6g}" ixy="0" ixz="0" iyz="0"/></inertial>')
    shape = f'<box size="{_v(size)}"/>'
    return f'<link name="{name}">{inertial}{_geometry(shape, xyz, (0, 0, 0), rgba)}</link>'


def _empty_link(name: str) -> str:
    """A frame with a negligible mass (pybullet gives a link with no inertial 1 kg)."""
    return (f'<link name="{name}"><inertial><mass value="1e-4"/>'
            f'<inertia ixx="1e-8" iyy="1e-8" izz="1e-8" ixy="0" ixz="0" iyz="0"/></inertial></link>')


def _joint(name: str, kind: str, parent: str, child: str, xyz, rpy=(0.0, 0.0, 0.0), axis=(0, 0, 1),
           limit: float | None = None, lower: float | None = None) -> str:
    limits = "" if limit is None else (f'<limit lower="{-limit if lower is None else lower}" upper="{limit}" '
                                       f'effort="150" velocity="3.14"/>')
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_v(xyz)}" rpy="{_v(rpy)}"/><axis xyz="{_v(axis)}"/>{limits}</joint>')


def ur5e_urdf() -> str:
    """The URDF text of the UR5e with its gripper."""
    grey, blue, dark = "0.7 0.7 0.72 1", "0.35 0.55 0.8 1", "0.2 0.2 0.2 1"
    parts = [_cylinder_link("base_link", 4.0, 0.075, 0.09, (0, 0, 0.045), (0, 0, 0), grey)]
    parent = "base_link"
    for i in range(6):
        radius, length, xyz, rpy = _SHAPES[i]
        parts.append(_cylinder_link(LINKS[i], MASSES[i], radius, length, xyz, rpy, blue if i in (1, 2) else grey))
        a, alpha = (A[i - 1], ALPHA[i - 1]) if i else (0.0, 0.0)
        origin = (a, -D[i] * math.sin(alpha), D[i] * math.cos(alpha))
        parts.append(_joint(JOINTS[i], "revolute", parent, LINKS[i], origin, (alpha, 0, 0), limit=LIMITS[i]))
        parent = LINKS[i]
    parts += [
        _empty_link("tool0"),
        _joint("wrist_3-tool0", "fixed", "wrist_3_link", "tool0", (0, 0, 0)),
        _box_link("palm", 0.3, (0.1, 0.04, 0.05), (0, 0, 0.025), dark),
        _joint("tool0-palm", "fixed", "tool0", "palm", (0, 0, 0)),
    ]
    for name, side in zip(FINGER_JOINTS, (1, -1)):
        finger = name.removesuffix("_joint")
        parts += [_box_link(finger, 0.05, (0.012, 0.02, 0.1), (side * 0.006, 0, 0.0), dark),
                  _joint(name, "prismatic", "palm", finger, (0, 0, 0.1), axis=(side, 0, 0),
                         limit=FINGER_TRAVEL, lower=0.0)]
    parts += [_empty_link("tcp"), _joint("tool0-tcp", "fixed", "tool0", "tcp", (0, 0, TCP_OFFSET))]
    return '<?xml version="1.0"?>\n<robot name="ur5e">' + "\n".join(parts) + "</robot>\n"


def ur5e_urdf_path() -> Path:
    """The URDF, written once to the temp folder under a name from its content."""
    text = ur5e_urdf()
    path = Path(tempfile.gettempdir()) / f"sct-ur5e-{hashlib.sha256(text.encode()).hexdigest()[:12]}.urdf"
    if not path.exists():
        partial = path.with_suffix(f".{id(text)}.tmp")
        partial.write_text(text, encoding="utf-8")
        partial.replace(path)
    return path

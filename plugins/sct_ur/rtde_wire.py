"""The RTDE wire format (protocol version 2) as the controller speaks it on port 30004: packet
framing (``uint16`` size, ``uint8`` type, payload, big-endian), the types of the controller's
input and output variables, and their packing.  The loopback peer speaks it; ur-rtde is the
client."""

from __future__ import annotations

import re
import struct
from typing import Any

HEADER = struct.Struct(">HB")
PROTOCOL_VERSION = 2
#: packet types
REQUEST_PROTOCOL_VERSION, GET_URCONTROL_VERSION, TEXT_MESSAGE = ord("V"), ord("v"), ord("M")
DATA_PACKAGE, SETUP_OUTPUTS, SETUP_INPUTS, START, PAUSE = ord("U"), ord("O"), ord("I"), ord("S"), ord("P")

#: RTDE type name -> struct format
FORMATS = {"BOOL": "?", "UINT8": "B", "UINT32": "I", "UINT64": "Q", "INT32": "i", "DOUBLE": "d",
           "VECTOR3D": "3d", "VECTOR6D": "6d", "VECTOR6INT32": "6i", "VECTOR6UINT32": "6I"}

_V6D = ["target_q", "target_qd", "target_qdd", "target_current", "target_moment", "actual_q", "actual_qd",
        "actual_current", "joint_control_output", "actual_TCP_pose", "actual_TCP_speed", "actual_TCP_force",
        "target_TCP_pose", "target_TCP_speed", "joint_temperatures", "actual_joint_voltage",
        "actual_current_as_torque", "ft_raw_wrench", "payload_inertia"]
_DOUBLE = ["timestamp", "actual_execution_time", "speed_scaling", "target_speed_fraction", "actual_momentum",
           "actual_main_voltage", "actual_robot_voltage", "actual_robot_current", "standard_analog_input0",
           "standard_analog_input1", "standard_analog_output0", "standard_analog_output1", "io_current",
           "tool_analog_input0", "tool_analog_input1", "tool_output_current", "tool_temperature", "payload"]
_UINT32 = ["runtime_state", "robot_status_bits", "safety_status_bits", "analog_io_types", "tool_analog_input_types",
           "output_bit_registers0_to_31", "output_bit_registers32_to_63", "euromap67_input_bits",
           "euromap67_output_bits"]
#: output variable -> RTDE type (registers by pattern, see ``output_type``)
OUTPUTS: dict[str, str] = {
    **{name: "VECTOR6D" for name in _V6D}, **{name: "DOUBLE" for name in _DOUBLE},
    **{name: "UINT32" for name in _UINT32},
    "actual_digital_input_bits": "UINT64", "actual_digital_output_bits": "UINT64",
    "robot_mode": "INT32", "safety_mode": "INT32", "safety_status": "INT32", "tool_mode": "UINT8",
    "tool_output_voltage": "INT32", "tool_output_mode": "UINT8", "tool_digital_output0_mode": "UINT8",
    "tool_digital_output1_mode": "UINT8", "joint_mode": "VECTOR6INT32", "actual_tool_accelerometer": "VECTOR3D",
    "elbow_position": "VECTOR3D", "elbow_velocity": "VECTOR3D", "payload_cog": "VECTOR3D",
    "script_control_line": "UINT32", "input_bit_registers0_to_31": "UINT32",
    "input_bit_registers32_to_63": "UINT32",
}
#: input variable -> RTDE type (registers by pattern, see ``input_type``)
INPUTS: dict[str, str] = {
    "standard_digital_output_mask": "UINT8", "standard_digital_output": "UINT8",
    "configurable_digital_output_mask": "UINT8", "configurable_digital_output": "UINT8",
    "tool_digital_output_mask": "UINT8", "tool_digital_output": "UINT8",
    "speed_slider_mask": "UINT32", "speed_slider_fraction": "DOUBLE",
    "standard_analog_output_mask": "UINT8", "standard_analog_output_type": "UINT8",
    "standard_analog_output_0": "DOUBLE", "standard_analog_output_1": "DOUBLE",
    "input_bit_registers0_to_31": "UINT32", "input_bit_registers32_to_63": "UINT32",
}
_REGISTER = re.compile(r"^(input|output)_(int|double|bit)_register_(\d+)$")
_REGISTER_TYPES = {"int": "INT32", "double": "DOUBLE", "bit": "BOOL"}


def _register_type(name: str, side: str) -> str | None:
    match = _REGISTER.match(name)
    if not match or match[1] != side:
        return None
    number, kind = int(match[3]), match[2]
    if not (64 <= number <= 127 if kind == "bit" else 0 <= number <= 47):
        return None
    return _REGISTER_TYPES[kind]


def output_type(name: str) -> str | None:
    """The RTDE type of output variable ``name`` (``None``: the controller does not know it)."""
    return OUTPUTS.get(name) or _register_type(name, "output") or _register_type(name, "input")


def input_type(name: str) -> str | None:
    """The RTDE type of input variable ``name`` (``None``: the controller does not know it)."""
    return INPUTS.get(name) or _register_type(name, "input")


def recipe_struct(types: list[str]) -> struct.Struct:
    """The big-endian struct of a data package's values of ``types`` (after the recipe id)."""
    return struct.Struct(">" + "".join(FORMATS[t] for t in types))


def packet(kind: int, payload: bytes = b"") -> bytes:
    """One framed packet."""
    return HEADER.pack(HEADER.size + len(payload), kind) + payload


def pack_values(recipe_id: int, types: list[str], values: list[Any]) -> bytes:
    """A data package's payload: the recipe id and ``values`` (vectors as sequences)."""
    flat: list[Any] = []
    for value in values:
        flat.extend(value) if isinstance(value, (list, tuple)) else flat.append(value)
    return bytes([recipe_id]) + recipe_struct(types).pack(*flat)


def unpack_values(types: list[str], payload: bytes) -> list[Any]:
    """The values of a data package's payload after its recipe id byte (vectors as tuples)."""
    flat = list(recipe_struct(types).unpack(payload))
    values: list[Any] = []
    for kind in types:
        width = int(FORMATS[kind][:-1] or 1)
        values.append(tuple(flat[:width]) if width > 1 else flat[0])
        del flat[:width]
    return values


"""The register-mode protocol and the URScript program that serves it on the arm.

The backend writes a target through ``RTDEIOInterface`` (input double registers 18-22: x, y, z,
speed, acceleration; input int register 19: the command; input int register 18 last: the
command's sequence number, the go flag) and reads the program's answer through
``RTDEReceiveInterface`` (output int register 12: the sequence number it last finished,
13: its status).  The orientation is fixed: the tool points straight down.  While a motion
runs the backend changes input int register 20 (a heartbeat) every ``HEARTBEAT_S``; where it
stays the same for ``WATCHDOG_S``, the program stops the arm (the backend is gone).
"""

from __future__ import annotations

from string import Template

from .kinematics import TOOL_DOWN_ROTVEC

# input registers (lower range: the ones RTDEIOInterface can write)
IN_SEQ, IN_COMMAND, IN_HEARTBEAT = 18, 19, 20
IN_X, IN_Y, IN_Z, IN_SPEED, IN_ACCELERATION = 18, 19, 20, 21, 22
# output registers (in RTDEReceiveInterface's default recipe)
OUT_DONE, OUT_STATUS = 12, 13
# commands
MOVE, STOP = 1, 2
# statuses
IDLE, MOVING, ARRIVED, STOPPED = 0, 1, 2, 3
STATUS_NAMES = {IDLE: "idle", MOVING: "moving", ARRIVED: "arrived", STOPPED: "stopped"}
#: seconds between the backend's heartbeats during a motion; how long the program waits for one
HEARTBEAT_S, WATCHDOG_S = 0.1, 1.0
#: the controller's program cycle (e-Series: 500 Hz)
CYCLE_S = 0.002

_PROGRAM = Template("""\
# sct register mode for the UR5e: run this program on the arm (a Script node in PolyScope, or
# sent to the secondary interface, port 30002), then run the ur5e backend with mode="registers".
def sct_register_mode():
  target = p[0, 0, 0, 0, 0, 0]
  speed = 0.1
  acceleration = 0.3
  seen = read_input_integer_register($in_seq)
  worker = 0
  beat = read_input_integer_register($in_heartbeat)
  stale = 0
  thread mover():
    movel(target, a=acceleration, v=speed)
    enter_critical
    write_output_integer_register($out_status, $arrived)
    write_output_integer_register($out_done, seen)
    exit_critical
  end
  write_output_integer_register($out_done, seen)
  write_output_integer_register($out_status, $idle)
  while True:
    seq = read_input_integer_register($in_seq)
    if seq != seen:
      enter_critical
      if read_output_integer_register($out_status) == $moving_status:
        kill worker
      end
      seen = seq
      exit_critical
      if read_input_integer_register($in_command) == $move:
        x = read_input_float_register($in_x)
        y = read_input_float_register($in_y)
        z = read_input_float_register($in_z)
        target = p[x, y, z, $rx, $ry, $rz]
        speed = read_input_float_register($in_speed)
        acceleration = read_input_float_register($in_acceleration)
        write_output_integer_register($out_status, $moving_status)
        worker = run mover()
      else:
        stopl(2.0)
        write_output_integer_register($out_status, $stopped)
        write_output_integer_register($out_done, seq)
      end
    end
    if read_input_integer_register($in_heartbeat) != beat:
      beat = read_input_integer_register($in_heartbeat)
      stale = 0
    elif stale <= $watchdog_cycles:
      stale = stale + 1
    end
    if stale > $watchdog_cycles:
      enter_critical
      lost = read_output_integer_register($out_status) == $moving_status
      if lost:
        kill worker
      end
      exit_critical
      if lost:
        stopl(2.0)
        write_output_integer_register($out_status, $stopped)
        write_output_integer_register($out_done, seen)
      end
    end
    sync()
  end
end
sct_register_mode()
""")


def register_program() -> str:
    """The URScript program of register mode (the loopback peer simulates it)."""
    rx, ry, rz = TOOL_DOWN_ROTVEC
    return _PROGRAM.substitute(
        in_seq=IN_SEQ, in_command=IN_COMMAND, in_heartbeat=IN_HEARTBEAT, watchdog_cycles=round(WATCHDOG_S / CYCLE_S),
        in_x=IN_X, in_y=IN_Y, in_z=IN_Z, in_speed=IN_SPEED, in_acceleration=IN_ACCELERATION, out_done=OUT_DONE,
        out_status=OUT_STATUS, move=MOVE, idle=IDLE, moving_status=MOVING, arrived=ARRIVED, stopped=STOPPED,
        rx=f"{rx:.6f}", ry=f"{ry:.6f}", rz=f"{rz:.6f}")

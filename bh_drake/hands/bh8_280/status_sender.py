"""The BH8-280 driver's bh8_status, from the station's ports."""
import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from . import transmission as bh8
from .lcmtypes import bh8_status

# (input port, size): what the status is made of
INPUTS = (("hand_state", 16), ("motor_torque", 4), ("motor_mode", 4), ("clutch_engaged", 3),
          ("breakaway_angles", 6), ("normal_forces", 3), ("bookkeeping", 5))


class Bh8StatusSender(LeafSystem):
    r"""The station's measurements as one bh8_status message.

    @system
    name: Bh8StatusSender
    input_ports:
    - hand_state        [q; v] (16; rad, rad/s), plant order
    - motor_torque      (4, N m), what the motors apply (Bh8CommandReceiver)
    - motor_mode        (4), bh8_command.MODE_* in effect
    - clutch_engaged    (3), 1 engaged
    - breakaway_angles  (6, rad), per finger proximal and distal at breakaway
    - normal_forces     (3, N), the fingertips' (the station's contact sensor)
    - bookkeeping       (5), Bh8CommandReceiver's
    output_ports:
    - status            bh8_status (abstract), utime the wall clock (us)
    @endsystem

    Motor angles are w = P q (transmission.motor_projection). The status's
    utime is the host's wall clock, as a driver of the real hand stamps it,
    so a controller on the same host can time the round trip of its commands.
    """

    def __init__(self):
        super().__init__()
        self._P = bh8.motor_projection()
        self._inputs = [(name, self.DeclareVectorInputPort(name, size)) for name, size in INPUTS]
        self.DeclareAbstractOutputPort("status", lambda: AbstractValue.Make(bh8_status()),
                                       self._calc)

    def _calc(self, context, output):
        u = {name: port.Eval(context) for name, port in self._inputs}
        x, book = u["hand_state"], u["bookkeeping"]
        msg = bh8_status()
        msg.utime = int(time.time() * 1e6)
        msg.joint_position_rad, msg.joint_velocity_rad_per_s = list(x[:8]), list(x[8:])
        msg.motor_position_rad = list(self._P @ x[:8])
        msg.motor_torque_nm = list(u["motor_torque"])
        msg.motor_mode = [int(m) for m in u["motor_mode"]]
        msg.clutch_engaged = [int(e > 0.5) for e in u["clutch_engaged"]]
        msg.breakaway_angle_rad = list(u["breakaway_angles"])
        msg.fingertip_normal_force_n = list(np.maximum(u["normal_forces"], 0.0))
        msg.last_command_utime = int(book[0])
        msg.command_count, msg.malformed_command_count, msg.watchdog_trip_count = \
            (int(b) for b in book[1:4])
        output.set_value(msg)

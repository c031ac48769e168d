"""The BH8-280 driver's bh8_status, from the station's ports."""
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ...hand_interface.base import utime_of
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
    - status            bh8_status (abstract), utime the driver's time (us)
    @endsystem

    Motor angles are w = P q (transmission.motor_projection). The status's
    utime is the driver's context time (us), as Drake's drivers stamp theirs:
    with last_command_utime, the controller's stamp of the command it
    applies, it gives the loop's delay in simulated time.
    """

    def __init__(self):
        super().__init__()
        self._P = bh8.motor_projection()
        self._inputs = [(name, self.DeclareVectorInputPort(name, size)) for name, size in INPUTS]
        self.DeclareAbstractOutputPort("status", lambda: AbstractValue.Make(bh8_status()),
                                       self._calc)

    def _calc(self, context, output):
        # Python floats and ints (tolist): what the message's encoder packs, made
        # in one call per port (it runs at the status rate in a real-time driver).
        x, torque, mode, engaged, angles, fn, book = (port.Eval(context)
                                                      for _, port in self._inputs)
        msg = bh8_status()
        msg.utime = utime_of(context.get_time())
        msg.joint_position_rad, msg.joint_velocity_rad_per_s = x[:8].tolist(), x[8:].tolist()
        msg.motor_position_rad = (self._P @ x[:8]).tolist()
        msg.motor_torque_nm = torque.tolist()
        msg.motor_mode = mode.astype(int).tolist()
        msg.clutch_engaged = (engaged > 0.5).astype(int).tolist()
        msg.breakaway_angle_rad = angles.tolist()
        msg.fingertip_normal_force_n = np.maximum(fn, 0.0).tolist()
        msg.last_command_utime, msg.command_count, msg.malformed_command_count, \
            msg.watchdog_trip_count = book[:4].astype(int).tolist()
        output.set_value(msg)

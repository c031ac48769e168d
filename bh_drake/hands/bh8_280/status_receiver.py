"""The controller's side of bh8_status: the message -> the station's port values."""
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from .lcmtypes import bh8_command, bh8_status

# (output port, size, the message's values)
OUTPUTS = (
    ("hand_state", 16, lambda m: np.r_[m.joint_position_rad, m.joint_velocity_rad_per_s]),
    ("clutch_engaged", 3, lambda m: np.asarray(m.clutch_engaged, float)),
    ("breakaway_angles", 6, lambda m: np.asarray(m.breakaway_angle_rad)),
    ("normal_forces", 3, lambda m: np.asarray(m.fingertip_normal_force_n)),
    ("motor_torque", 4, lambda m: np.asarray(m.motor_torque_nm)),
    ("motor_idle", 4, lambda m: (np.asarray(m.motor_mode) == bh8_command.MODE_IDLE) * 1.0),
    ("last_command_utime", 1, lambda m: np.array([float(m.last_command_utime)])),
)


class Bh8StatusReceiver(LeafSystem):
    r"""A bh8_status as the station's output ports.

    @system
    name: Bh8StatusReceiver
    input_ports:
    - status              bh8_status (abstract), the latest received
    output_ports:
    - hand_state          [q; v] (16; rad, rad/s), plant order
    - clutch_engaged      (3), 1 engaged
    - breakaway_angles    (6, rad)
    - normal_forces       (3, N), the fingertips'
    - motor_torque        (4, N m), what the motors apply
    - motor_idle          (4), 1 while a motor is idle
    - last_command_utime  (1, us), the last command the driver applied
    @endsystem
    """

    def __init__(self):
        super().__init__()
        port = self.DeclareAbstractInputPort("status", AbstractValue.Make(bh8_status()))
        for name, size, read in OUTPUTS:
            self.DeclareVectorOutputPort(
                name, size, lambda c, o, read=read: o.SetFromVector(read(port.Eval(c))),
                prerequisites_of_calc={port.ticket()})

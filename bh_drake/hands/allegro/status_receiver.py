"""The controller's side of lcmt_allegro_status: the message -> the station's port values."""
import numpy as np
from drake import lcmt_allegro_status
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from .geometry import NUM_JOINTS

_N = NUM_JOINTS
# (output port, size, the message's values)
OUTPUTS = (
    ("hand_state", 2 * _N,
     lambda m: np.r_[m.joint_position_measured, m.joint_velocity_estimated]),
    ("motor_torque", _N, lambda m: np.asarray(m.joint_torque_commanded, float)),
)


def _empty(m) -> bool:
    return m.num_joints == 0


class AllegroStatusReceiver(LeafSystem):
    r"""An lcmt_allegro_status as the station's output ports.

    @system
    name: AllegroStatusReceiver
    input_ports:
    - status        lcmt_allegro_status (abstract), the latest received
    output_ports:
    - hand_state    [q; v] (32; rad, rad/s), plant order (zeros before any status)
    - motor_torque  (16, N m), what the motors apply
    @endsystem
    """

    def __init__(self):
        super().__init__()
        port = self.DeclareAbstractInputPort("status",
                                             AbstractValue.Make(lcmt_allegro_status()))
        for name, size, read in OUTPUTS:
            self.DeclareVectorOutputPort(
                name, size, lambda c, o, read=read, size=size: o.SetFromVector(
                    np.zeros(size) if _empty(port.Eval(c)) else read(port.Eval(c))),
                prerequisites_of_calc={port.ticket()})

"""The Allegro driver's lcmt_allegro_status, from the station's ports."""
import numpy as np
from drake import lcmt_allegro_status
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ...hand_interface.base import utime_of
from .geometry import NUM_JOINTS

_N = NUM_JOINTS


class AllegroStatusSender(LeafSystem):
    r"""The station's measurements as one lcmt_allegro_status message.

    @system
    name: AllegroStatusSender
    input_ports:
    - hand_state      [q; v] (32; rad, rad/s), plant order
    - motor_torque    (16, N m), what the motors apply (AllegroCommandReceiver)
    - position_commanded  (16, rad), the position command in effect (0 before any)
    output_ports:
    - status          lcmt_allegro_status (abstract), utime the driver's time (us)
    @endsystem

    Drake's message has no field for the driver's bookkeeping: the
    controller cannot see which command the driver applied (no round trip),
    and the counts stay in the driver's own log.
    """

    def __init__(self):
        super().__init__()
        self._x = self.DeclareVectorInputPort("hand_state", 2 * _N)
        self._tau = self.DeclareVectorInputPort("motor_torque", _N)
        self._pos = self.DeclareVectorInputPort("position_commanded", _N)
        self.DeclareAbstractOutputPort(
            "status", lambda: AbstractValue.Make(lcmt_allegro_status()), self._calc)

    def _calc(self, context, output):
        x = self._x.Eval(context)
        msg = lcmt_allegro_status()
        msg.utime = utime_of(context.get_time())
        msg.num_joints = _N
        msg.joint_position_measured = x[:_N].tolist()
        msg.joint_velocity_estimated = x[_N:].tolist()
        msg.joint_position_commanded = np.asarray(self._pos.Eval(context)).tolist()
        msg.joint_torque_commanded = np.asarray(self._tau.Eval(context)).tolist()
        output.set_value(msg)

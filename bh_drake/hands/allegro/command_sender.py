"""The controller's side of lcmt_allegro_command: its torques -> the message."""
import numpy as np
from drake import lcmt_allegro_command
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ...hand_interface.base import utime_of
from .geometry import NUM_JOINTS

_N = NUM_JOINTS


class AllegroCommandSender(LeafSystem):
    r"""The controller's joint torques as a torque-mode lcmt_allegro_command.

    @system
    name: AllegroCommandSender
    input_ports:
    - actuation   u (16, N m), one per joint in plant order
    output_ports:
    - command     lcmt_allegro_command (abstract): num_torques 16, no positions
    @endsystem

    u is clipped to ``max_torque`` (N m), as the simulated station clips its
    actuators (the driver refuses a torque beyond it). utime is the
    controller's context time (us), as Drake's Allegro sender stamps it.
    """

    def __init__(self, max_torque: float):
        super().__init__()
        self._max = float(max_torque)
        self._u = self.DeclareVectorInputPort("actuation", _N)
        self.DeclareAbstractOutputPort(
            "command", lambda: AbstractValue.Make(lcmt_allegro_command()), self._calc)

    def _calc(self, context, output):
        msg = lcmt_allegro_command()
        msg.utime = utime_of(context.get_time())
        msg.num_joints, msg.joint_position = 0, []
        msg.num_torques = _N
        msg.joint_torque = np.clip(self._u.Eval(context), -self._max, self._max).tolist()
        output.set_value(msg)

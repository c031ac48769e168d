"""The controller's side of bh8_command: its torques -> the message."""
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ...hand_interface.base import utime_of
from . import transmission as bh8
from .lcmtypes import bh8_command


class Bh8CommandSender(LeafSystem):
    r"""The controller's motor torques as a torque-mode bh8_command.

    @system
    name: Bh8CommandSender
    input_ports:
    - actuation   u (4, N m proximal-joint-equivalent), [spread, f1, f2, f3]
    output_ports:
    - command     bh8_command (abstract): every motor in torque mode
    @endsystem

    u is clipped to ``max_torque`` (N m), as the simulated station clips its
    actuators (the driver refuses a torque beyond it as malformed). utime is
    the controller's context time (us, ``utime_of``), as Drake's iiwa and
    Allegro senders stamp it: a run in lockstep is deterministic, and the
    driver's status echoes it, so a loop can time its round trip.
    """

    def __init__(self, max_torque: float):
        super().__init__()
        self._max = float(max_torque)
        self._u = self.DeclareVectorInputPort("actuation", bh8.NUM_MOTORS)
        self.DeclareAbstractOutputPort("command", lambda: AbstractValue.Make(bh8_command()),
                                       self._calc)

    def _calc(self, context, output):
        msg = bh8_command()
        msg.utime = utime_of(context.get_time())
        msg.mode = [bh8_command.MODE_TORQUE] * bh8.NUM_MOTORS
        msg.motor_torque_nm = np.minimum(np.maximum(self._u.Eval(context), -self._max),
                                         self._max).tolist()
        output.set_value(msg)

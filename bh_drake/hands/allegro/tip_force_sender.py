"""The Allegro driver's fingertip normal forces as Drake's lcmt_scope."""
import numpy as np
from drake import lcmt_scope
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem

from ...hand_interface.base import utime_of


class TipForceSender(LeafSystem):
    r"""The station's fingertip normal forces as one lcmt_scope message.

    @system
    name: TipForceSender
    input_ports:
    - normal_forces   (n, N), each fingertip's force along its push direction
    output_ports:
    - tip_forces      lcmt_scope (abstract): utime the driver's time (us),
                      value the n forces in the hand's finger order
    @endsystem

    Drake's lcmt_allegro_status has no field for a fingertip's force; a real
    hand's tip sensors (or the node reading them) publish this message beside
    it (docs/hands.md, the Allegro over LCM).
    """

    def __init__(self, num_fingers: int):
        super().__init__()
        self._f = self.DeclareVectorInputPort("normal_forces", num_fingers)
        self.DeclareAbstractOutputPort(
            "tip_forces", lambda: AbstractValue.Make(lcmt_scope()), self._calc)

    def _calc(self, context, output):
        f = np.asarray(self._f.Eval(context), float)
        msg = lcmt_scope()
        msg.utime = utime_of(context.get_time())
        msg.size = f.size
        msg.value = f.tolist()
        output.set_value(msg)

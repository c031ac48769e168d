"""The controller's side of the fingertip forces' lcmt_scope."""
import numpy as np
from drake import lcmt_scope
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem


class TipForceReceiver(LeafSystem):
    r"""An lcmt_scope of the n fingertip normal forces as the station's port.

    @system
    name: TipForceReceiver
    input_ports:
    - tip_forces      lcmt_scope (abstract), the latest received
    output_ports:
    - normal_forces   (n, N), zeros before any message
    @endsystem

    A message of another size than the hand's fingers reads as zeros: the
    grip then sees no force rather than another hand's forces.
    """

    def __init__(self, num_fingers: int):
        super().__init__()
        self._n = num_fingers
        port = self.DeclareAbstractInputPort("tip_forces", AbstractValue.Make(lcmt_scope()))
        self.DeclareVectorOutputPort(
            "normal_forces", num_fingers, lambda c, o: o.SetFromVector(self._read(port.Eval(c))),
            prerequisites_of_calc={port.ticket()})

    def _read(self, msg) -> np.ndarray:
        value = np.asarray(msg.value, float)
        ok = msg.size == self._n and value.size == self._n and np.all(np.isfinite(value))
        return value if ok else np.zeros(self._n)

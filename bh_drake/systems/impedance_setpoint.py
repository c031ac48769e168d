"""A fixed X_d for the impedance filter: plain impedance control (IMC)."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


class ImpedanceSetpoint(LeafSystem):
    """X_d held constant: the paper's IMC baseline is eq. 32 with this X_d.

    @system
    name: ImpedanceSetpoint
    input_ports:
    - normal_forces      F_n (N), n (unused; declared so every grasp law has
                         the same ports)
    output_ports:
    - desired_position   X_d (m), n: along each push direction, 0 = nominal surface
    @endsystem

    n is the size of ``desired_position``, one per contact.
    """

    def __init__(self, desired_position):
        super().__init__()
        self._xd = np.atleast_1d(np.asarray(desired_position, float)).copy()
        n = self._xd.size
        self.DeclareVectorInputPort("normal_forces", n)
        self.DeclareVectorOutputPort("desired_position", n, self._calc,
                                     prerequisites_of_calc={self.nothing_ticket()})

    def _calc(self, context, output: BasicVector):
        output.SetFromVector(self._xd)

"""A user's own joint controller, plugged in by its dotted path
``pd_controller:make_pd`` (tests/ on PYTHONPATH): independent-joint PD, no model."""
import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

KP = 0.4      # N m / rad
KD = 0.01     # N m s / rad


class JointPD(LeafSystem):
    """tau = KP (q_d - q) + KD (v_d - v), with InverseDynamicsController's ports."""

    def __init__(self, n: int):
        super().__init__()
        self._n = n
        self._x = self.DeclareVectorInputPort("estimated_state", 2 * n)
        self._xd = self.DeclareVectorInputPort("desired_state", 2 * n)
        self.DeclareVectorInputPort("desired_acceleration", n)
        self.DeclareVectorOutputPort("generalized_force", n, self._calc,
                                     prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output: BasicVector):
        x, xd, n = self._x.Eval(context), self._xd.Eval(context), self._n
        output.SetFromVector(KP * (xd[:n] - x[:n]) + KD * (xd[n:] - x[n:]))


def make_pd(controller_plant, cfg, setup):
    return JointPD(controller_plant.num_velocities())


def make_pd_two_arguments(controller_plant, cfg):
    """The factory form before bh_drake 0.3 (no grasp setup): refused."""
    return JointPD(controller_plant.num_velocities())


class _NoForce(LeafSystem):
    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("estimated_state", 16)
        self.DeclareVectorOutputPort("torque", 8, lambda c, o: o.SetFromVector(np.zeros(8)))


def make_wrong_ports(controller_plant, cfg, setup):
    """A factory whose system lacks the desired_state input and generalized_force output."""
    return _NoForce()

"""A joint law's commanded acceleration through Drake's InverseDynamics."""
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder


class InverseDynamicsServo(Diagram):
    """tau = M(q) a_cmd + C(q, v) v + G(q) (N m) on the controller's plant, of
    a law's ``commanded_acceleration`` (rad/s^2), in C++.

    @system
    name: InverseDynamicsServo
    input_ports:
    - estimated_state       to the law and to InverseDynamics
    - desired_state         the law's
    - desired_acceleration  the law's
    output_ports:
    - generalized_force     InverseDynamics' tau (N m) at a_cmd
    - commanded_acceleration  the law's a_cmd (rad/s^2)
    - robust_gain           the law's L (rad/s^3)
    @endsystem

    The law (a SlidingModeJointController in joint coordinates) computes its
    own torque from the same three plant calls (SetPositionsAndVelocities,
    CalcForceElementsContribution, CalcInverseDynamics); Drake's
    InverseDynamics makes them in C++, to the same bits, instead of three
    calls from Python a step. The ports are Drake's InverseDynamicsController's
    (eq. 30's tau, the registry's joint-space contract).
    """

    def __init__(self, law, controller_plant):
        super().__init__()
        b = DiagramBuilder()
        b.AddNamedSystem("law", law)
        inv = b.AddNamedSystem("inverse_dynamics", InverseDynamics(
            controller_plant, InverseDynamics.InverseDynamicsMode.kInverseDynamics))
        for name in ("estimated_state", "desired_state", "desired_acceleration"):
            b.ExportInput(law.GetInputPort(name), name)
        b.ConnectInput("estimated_state", inv.get_input_port_estimated_state())
        b.Connect(law.GetOutputPort("commanded_acceleration"),
                  inv.get_input_port_desired_acceleration())
        b.ExportOutput(inv.get_output_port_generalized_force(), "generalized_force")
        for name in ("commanded_acceleration", "robust_gain"):
            b.ExportOutput(law.GetOutputPort(name), name)
        b.BuildInto(self)
        self.law = law

    def get_input_port_estimated_state(self):
        return self.GetInputPort("estimated_state")

    def get_input_port_desired_state(self):
        return self.GetInputPort("desired_state")

    def get_input_port_desired_acceleration(self):
        return self.GetInputPort("desired_acceleration")

    def get_output_port_generalized_force(self):
        return self.GetOutputPort("generalized_force")

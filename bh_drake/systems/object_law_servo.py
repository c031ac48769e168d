"""An object law's torque summed in C++, its inverse dynamics by Drake."""
from pydrake.systems.controllers import InverseDynamics
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, PortSwitch

from ..split import AddSplit

# The law's inputs the servo passes on (hand_state and previous_torque are
# read here too).
INPUTS = ("hand_state", "object_state", "desired_motion", "contact_points",
          "contact_normals", "contact_moments", "internal_force", "previous_torque", "phase")


class ObjectLawServo(Diagram):
    """The ObjectSlidingModeController's torque (eq. 17-20) with its inverse
    dynamics M_f q_r'' + C_f v + N_f made by Drake's InverseDynamics (C++).

    @system
    name: ObjectLawServo
    input_ports:
    - hand_state            to the law and to InverseDynamics
    - object_state          the law's
    - desired_motion        the law's
    - contact_points        the law's
    - contact_normals       the law's
    - contact_moments       the law's
    - internal_force        the law's
    - previous_torque       the law's, and the torque until its latch
    - phase                 the law's
    output_ports:
    - generalized_force     tau (N m), 8: previous_torque until the latch, then
                            (ID(q_r'') + tau_c) + jump, summed in that order
    @endsystem

    The law's torque_parts are split and summed in C++ (Selector, Adder) and a
    PortSwitch on its torque_selector picks previous_torque or the sum: the
    same bits as the law's own generalized_force (Drake's InverseDynamics makes
    the same three plant calls, and Adder sums its inputs in order), with
    those three calls and the sums out of Python each step. The selector is
    one call a step while the law's state moves (the super-twisting integral).
    """

    def __init__(self, law, controller_plant):
        super().__init__()
        n = controller_plant.num_velocities()
        b = DiagramBuilder()
        b.AddNamedSystem("law", law)
        for name in INPUTS:
            b.ExportInput(law.GetInputPort(name), name)
        parts = AddSplit(b, "torque_parts", law.GetOutputPort("torque_parts"),
                         [("acceleration", n), ("contact_torque", n), ("blend", n)])
        inv = b.AddNamedSystem("inverse_dynamics", InverseDynamics(
            controller_plant, InverseDynamics.InverseDynamicsMode.kInverseDynamics))
        b.ConnectInput("hand_state", inv.get_input_port_estimated_state())
        b.Connect(parts["acceleration"], inv.get_input_port_desired_acceleration())
        total = b.AddNamedSystem("sum", Adder(3, n))
        for k, port in enumerate((inv.get_output_port_generalized_force(),
                                  parts["contact_torque"], parts["blend"])):
            b.Connect(port, total.get_input_port(k))
        switch = b.AddNamedSystem("switch", PortSwitch(n))
        b.ConnectInput("previous_torque", switch.DeclareInputPort("previous_torque"))
        b.Connect(total.get_output_port(), switch.DeclareInputPort("law"))
        b.Connect(law.GetOutputPort("torque_selector"), switch.get_port_selector_input_port())
        b.ExportOutput(switch.get_output_port(), "generalized_force")
        b.BuildInto(self)
        self.law = law

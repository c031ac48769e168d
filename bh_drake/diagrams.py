"""The wiring, in small ``Add*`` steps: a config and a grasp setup -> a Drake diagram.

Nothing here plans or reads files: the grasp plan and the grip model come in
as a ``GraspSetup`` (bh_drake.grasp_setup), the controllers from the registry
(bh_drake.registry), the plant, sensor and disturbance from the hand station
(bh_drake.station). Experiments choose which ports to log (``log=``).

Joint tracking (Figs 3-5)::

    joint reference -> joint controller --hand_torque--> station --hand_state--> controller

Grasp and manipulation (Figs 6-8), phases picked by the PhaseSupervisor::

    station.normal_forces -> X_d law (afim | imc) -> ImpedanceFilter -> FingertipReference
        -> [switch: approach | grasp | own state] -> joint HOSM (+ J^T f feed-forward)
        -> [switch: grip | grip | object controller] -> station.hand_torque
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import DiagramBuilder, InputPortIndex
from pydrake.systems.primitives import (
    Adder,
    ConstantVectorSource,
    LogVectorOutput,
    PortSwitch,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from . import registry
from .config import Config
from .grasp_setup import GraspSetup, object_motion
from .kinematics import FINGER_JOINTS
from .plant import make_controller_plant
from .station import AddHandStation, HandStation, ObjectPlacement
from .trajectories import quintic_rise

PHASES = ("approach", "grasp", "manipulate")


def motor_target(cfg: Config) -> np.ndarray:
    """The BH8-280's motor angles (4, rad) for joints.target [sp, q2, q3]: the
    spread and each flexion motor at the proximal target q2 (the distal then
    sits at q2 / 3; the paper's own q3 is out of the coupled finger's reach)."""
    sp, q2, _ = cfg.joints.target
    return np.array([sp, q2, q2, q2])


def joint_target(cfg: Config) -> np.ndarray:
    """The paper's [sp, q2, q3] per finger -> the 8-vector in plant order (rad);
    on the BH8-280 the joint angles of motor_target."""
    if cfg.hand.model == "bh8_280":
        from .bh8 import joint_positions
        return joint_positions(motor_target(cfg))
    sp, q2, q3 = cfg.joints.target
    q = np.zeros(8)
    q[list(FINGER_JOINTS["f1"])] = [sp, q2, q3]
    q[list(FINGER_JOINTS["f2"])] = [sp, q2, q3]
    q[list(FINGER_JOINTS["f3"])] = [q2, q3]
    return q


def add_loggers(builder, ports: dict, names, period: float) -> dict:
    """A VectorLogSink every ``period`` s on each port of ``ports`` named in ``names``."""
    return {name: LogVectorOutput(ports[name], builder, period) for name in names
            if name in ports}


def AddLawSwitch(builder, name: str, outputs: dict, size: int):
    """One of several laws' ``outputs`` ({law: port}), picked by the diagram's
    input port ``name``; a lone law is passed through."""
    if len(outputs) == 1:
        return next(iter(outputs.values()))
    switch = builder.AddNamedSystem(f"{name}_switch", PortSwitch(size))
    for law, port in outputs.items():
        builder.Connect(port, switch.DeclareInputPort(law))
    builder.ExportInput(switch.get_port_selector_input_port(), name)
    return switch.get_output_port()


def AddJointReference(builder, name: str, traj):
    """[q_d; v_d] and a_d of ``traj`` from two C++ TrajectorySources."""
    state = builder.AddNamedSystem(name, TrajectorySource(traj, 1))
    acc = builder.AddNamedSystem(f"{name}_acceleration", TrajectorySource(traj.derivative(2)))
    return state.get_output_port(), acc.get_output_port()


def AddJointServo(builder, cfg: Config, name: str, controller_plant, state_port,
                  desired_state, desired_acceleration, clutch_engaged=None):
    """The registry's joint controller ``name`` on ``state_port``; its torque port.
    ``clutch_engaged`` (the BH8-280's transmission) goes to a controller that has it."""
    ctrl = builder.AddNamedSystem(name, registry.make("joint", name, controller_plant, cfg))
    builder.Connect(state_port, ctrl.GetInputPort("estimated_state"))
    builder.Connect(desired_state, ctrl.GetInputPort("desired_state"))
    builder.Connect(desired_acceleration, ctrl.GetInputPort("desired_acceleration"))
    if clutch_engaged is not None and ctrl.HasInputPort("clutch_engaged"):
        builder.Connect(clutch_engaged, ctrl.GetInputPort("clutch_engaged"))
    return ctrl.GetOutputPort("generalized_force")


def AddBh8Transmission(builder, cfg: Config, station: HandStation):
    """The BH8-280's transmission between 4 motor torques and the station's
    hand_torque; returns (its motor_torque input port, the system, the
    simulate() hook that applies its clutch state to the plant)."""
    from .bh8 import TransmissionSync
    from .systems.bh8_transmission import Bh8Transmission
    h = cfg.hand
    tx = builder.AddNamedSystem("bh8_transmission", Bh8Transmission(
        h.breakaway_torque, h.stall_speed, h.stall_time, h.idle_torque, cfg.plant.time_step))
    builder.Connect(station.port("hand_state"), tx.get_input_port_hand_state())
    builder.Connect(tx.get_output_port_generalized_force(), station.torque_input())
    return tx.get_input_port_motor_torque(), tx, TransmissionSync(station.plant, tx, station.hand)


@dataclass
class JointDiagram:
    diagram: object
    station: HandStation
    controller_plant: object
    loggers: dict = field(default_factory=dict)
    q_target: np.ndarray = None
    hooks: list = field(default_factory=list)     # simulate(hooks=): the BH8-280's clutches


def build_joint_tracking_diagram(cfg: Config, controller: str | None,
                                 replay: tuple | None = None, meshcat=None,
                                 log=("state", "desired_state", "torque")) -> JointDiagram:
    """Free-space joint tracking (Figs 3-5): reference -> controller -> station.

    ``controller=None`` applies zero torque, or with ``replay=(t, tau)`` the
    logged torques from a C++ ``TrajectorySource`` (zero-order hold): the same
    motion without the controller, the benchmark's floor. Loggable (every
    plant step): ``state`` [q; v], ``desired_state``, ``torque`` (what the
    actuators apply: the controller's output within the effort limits, N m,
    without the disturbance) and ``controller_torque`` (what it asked for).
    """
    builder = DiagramBuilder()
    station = AddHandStation(builder, cfg, meshcat=meshcat)
    q_target = joint_target(cfg)
    motors = cfg.hand.model == "bh8_280"
    target = motor_target(cfg) if motors else q_target
    traj = quintic_rise(np.zeros(target.size), target, cfg.joints.ramp_time,
                        cfg.duration + 1.0)
    ref, acc = AddJointReference(builder, "joint_reference", traj)
    ports = {"state": station.port("hand_state"), "desired_state": ref,
             "torque": station.port("actuator_torque")}
    torque_in, hooks, clutch = station.torque_input(), [], None
    if motors:
        torque_in, tx, hook = AddBh8Transmission(builder, cfg, station)
        hooks.append(hook)
        clutch = tx.get_output_port_clutch_engaged()
        ports["desired_state"] = _joint_reference_of_motors(builder, ref)
    controller_plant = None
    if controller is None:
        torque = _open_loop_torque(builder, torque_in.size(), replay)
    else:
        controller_plant = make_controller_plant(cfg)
        torque = AddJointServo(builder, cfg, controller, controller_plant,
                               station.port("hand_state"), ref, acc, clutch)
        ports["controller_torque"] = torque
    builder.Connect(torque, torque_in)
    loggers = add_loggers(builder, ports, log, cfg.plant.time_step)
    return JointDiagram(builder.Build(), station, controller_plant, loggers, q_target, hooks)


def _joint_reference_of_motors(builder, motor_reference):
    """[q_d; v_d] (16) = [T w_d; T w_d'] of the BH8-280's motor reference (8)."""
    from pydrake.systems.primitives import MatrixGain
    from .bh8 import motor_map
    gain = builder.AddNamedSystem("joint_reference_of_motors",
                                  MatrixGain(np.kron(np.eye(2), motor_map())))
    builder.Connect(motor_reference, gain.get_input_port())
    return gain.get_output_port()


def _open_loop_torque(builder, n: int, replay):
    if replay is not None:
        t_log, tau_log = replay
        src = builder.AddNamedSystem("torque_replay", TrajectorySource(
            PiecewisePolynomial.ZeroOrderHold(t_log, np.asarray(tau_log).T)))
    else:
        src = builder.AddNamedSystem("zero_torque", ConstantVectorSource(np.zeros(n)))
    return src.get_output_port()


@dataclass
class GripChain:
    """The grasp force chain's ports (X_d, X_r, the joint references, the grip
    the model expects at X_r and its J^T f feed-forward, None when switched off)."""
    desired_position: object
    regulated_position: object
    desired_state: object
    desired_acceleration: object
    feedforward_torque: object | None
    expected_forces: object
    feedforward_system: object


def AddGripForceChain(builder, cfg: Config, setup: GraspSetup, law: str,
                      station: HandStation, controller_plant) -> GripChain:
    """X_d law -> ImpedanceFilter (eq. 32) -> FingertipReference, and the
    ExpectedContactTorque feed-forward of the grip the filter asks for."""
    from .systems.expected_contact_torque import ExpectedContactTorque
    from .systems.fingertip_reference import FingertipReference
    from .systems.impedance_filter import ImpedanceFilter
    g, imp, dt, plan = cfg.grasp, cfg.impedance, cfg.plant.time_step, setup.plan
    fn = AddInternalForceProjection(builder, setup, station.port("normal_forces"))
    xd_law = builder.AddNamedSystem(f"grasp_{law}", registry.make(
        "grasp", law, controller_plant, cfg))
    if xd_law.HasInputPort("normal_forces"):
        builder.Connect(fn, xd_law.GetInputPort("normal_forces"))
    # Each finger's impedance scaled by its share of the grip, so all fingers move
    # alike for the same relative force error (and touch together).
    ratio = setup.plan.force_ratio
    filt = builder.AddNamedSystem("impedance_filter", ImpedanceFilter(
        imp.mass * ratio, imp.damping * ratio, imp.stiffness * ratio, setup.force_targets, dt,
        -g.pregrasp_gap, setup.t_grasp))
    builder.Connect(xd_law.GetOutputPort("desired_position"),
                    filt.get_input_port_desired_position())
    builder.Connect(fn, filt.get_input_port_normal_forces())
    tip = builder.AddNamedSystem("fingertip_reference", FingertipReference(
        plan.p_WT_touch, plan.n_W, (-2 * g.pregrasp_gap, setup.press_depth)))
    for name in ("regulated_position", "regulated_rate", "regulated_acceleration"):
        builder.Connect(filt.GetOutputPort(name), tip.GetInputPort(name))
    ff = builder.AddNamedSystem("expected_contact_torque", ExpectedContactTorque(
        setup.force_basis, setup.force_coefficient_estimate, 3.0 * setup.force_targets,
        load=setup.carried_load))
    builder.Connect(station.port("hand_state"), ff.GetInputPort("estimated_state"))
    builder.Connect(filt.GetOutputPort("regulated_position"),
                    ff.GetInputPort("regulated_position"))
    feedforward = ff.GetOutputPort("generalized_force") if g.contact_feedforward else None
    return GripChain(xd_law.GetOutputPort("desired_position"),
                     filt.GetOutputPort("regulated_position"),
                     tip.GetOutputPort("desired_state"), tip.GetOutputPort("desired_acceleration"),
                     feedforward, ff.GetOutputPort("expected_forces"), ff)


def AddInternalForceProjection(builder, setup: GraspSetup, normal_forces):
    """F_n -> F_d + D (F_n - F_d): what the grip law sees, the measured forces'
    squeeze in full and the rest damped (D = setup.grip_projection; I for a
    pinch). A static AffineSystem."""
    from pydrake.systems.primitives import AffineSystem
    P = setup.grip_projection
    proj = builder.AddNamedSystem("internal_force_projection", AffineSystem(
        A=np.zeros((0, 0)), B=np.zeros((0, 3)), f0=np.zeros(0), C=np.zeros((3, 0)), D=P,
        y0=(np.eye(3) - P) @ setup.force_targets))
    builder.Connect(normal_forces, proj.get_input_port())
    return proj.get_output_port()


def AddPedestalWithdrawal(builder, cfg: Config, setup: GraspSetup, station: HandStation,
                          manipulation: bool, grip_feedforward=None) -> None:
    """The pedestal's desired height: raised (0) until the hold ends, then lowered
    grasp.withdraw_depth m by a quintic of grasp.withdraw_time s; the grip's
    feed-forward (if given) takes the object's weight over on the same quintic."""
    g = cfg.grasp
    start, end = setup.withdraw_start(manipulation), setup.t_end(manipulation) + 1.0
    traj = quintic_rise(np.zeros(1), [-g.withdraw_depth], g.withdraw_time, end, start)
    src = builder.AddNamedSystem("pedestal_schedule", TrajectorySource(traj, 1))
    builder.Connect(src.get_output_port(), station.system.GetInputPort("pedestal_desired_state"))
    if grip_feedforward is not None:
        share = builder.AddNamedSystem("load_share", TrajectorySource(
            quintic_rise(np.zeros(1), np.ones(1), g.withdraw_time, end, start)))
        builder.Connect(share.get_output_port(), grip_feedforward.GetInputPort("load_share"))


def AddGripServo(builder, cfg: Config, setup: GraspSetup, station: HandStation,
                 grip: GripChain, supervisor, controller_plant, moving: bool):
    """The joint HOSM on the approach reference (phase 0), then on the grip
    chain's (phase 1), plus the grip's J^T f feed-forward; its torque port.
    In phase 2 its torque is not used: it is given its own state as reference
    (zero error, its integral frozen), which also spares the fingertip
    reference's IK every step."""
    hand_state = station.port("hand_state")
    traj = quintic_rise(np.zeros(8), setup.plan.q_pregrasp, cfg.grasp.approach_time,
                        setup.t_end(moving) + 1.0)
    approach, approach_acc = AddJointReference(builder, "approach_reference", traj)
    zero_acc = builder.AddNamedSystem("zero_acceleration", ConstantVectorSource(np.zeros(8)))
    servo = AddJointServo(
        builder, cfg, "hosm", controller_plant, hand_state,
        AddPhaseSwitch(builder, supervisor, "desired_state", 16,
                       (approach, grip.desired_state, hand_state)),
        AddPhaseSwitch(builder, supervisor, "desired_acceleration", 8,
                       (approach_acc, grip.desired_acceleration, zero_acc.get_output_port())))
    if grip.feedforward_torque is None:
        return servo
    grip_torque = builder.AddNamedSystem("grip_torque", Adder(2, 8))
    builder.Connect(servo, grip_torque.get_input_port(0))
    builder.Connect(grip.feedforward_torque, grip_torque.get_input_port(1))
    return grip_torque.get_output_port()


def AddPhaseSwitch(builder, supervisor, name: str, size: int, sources):
    """A PortSwitch with one input per phase, in phase order (the selector layout
    PhaseSupervisor assumes); ``sources`` beyond the number of phases are ignored."""
    sw = builder.AddNamedSystem(f"{name}_switch", PortSwitch(size))
    for k, (phase, src) in enumerate(zip(PHASES[:supervisor.num_phases()], sources)):
        port = sw.DeclareInputPort(phase)
        assert port.get_index() == k + 1
        builder.Connect(src, port)
    builder.Connect(supervisor.get_output_port_selector(), sw.get_port_selector_input_port())
    return sw.get_output_port()


def AddObjectController(builder, cfg: Config, setup: GraspSetup, laws, station: HandStation,
                        grip: GripChain, controller_plant, previous_torque, supervisor,
                        moving: bool):
    """The object-space controller, which takes over in phase 2 (just before the
    support's withdrawal), and its desired motion X_do(t) relative to the pose
    it latches then: still, or (``moving``) from setup.t_manip a quintic lift
    and roll. ``laws``: one registry name, or several behind a PortSwitch whose
    selector is the diagram's input port ``object_law`` (GraspDiagram.select_law;
    a run of one of them equals its own diagram's: the others' outputs are not
    read). Returns (its torque port, the desired-motion port)."""
    m = cfg.manipulation
    target = np.concatenate(object_motion(cfg)) if moving else np.zeros(6)
    traj = quintic_rise(np.zeros(6), target, m.move_time, setup.t_end(moving) + 1.0,
                        start_time=setup.t_manip)
    desired = builder.AddNamedSystem("desired_object_motion", TrajectorySource(traj, 2))
    sources = {"hand_state": station.port("hand_state"),
               "object_state": station.port("object_state"),
               "desired_motion": desired.get_output_port(),
               **{name: station.port(name) for name in
                  ("contact_points", "contact_normals", "contact_moments")},
               "internal_force": grip.expected_forces, "previous_torque": previous_torque,
               "phase": supervisor.get_output_port_phase()}
    laws = (laws,) if isinstance(laws, str) else tuple(laws)
    torques = {}
    for law in laws:
        ctrl = builder.AddNamedSystem(f"object_{law}", registry.make(
            "object", law, controller_plant, cfg))
        for name, src in sources.items():
            if ctrl.HasInputPort(name):
                builder.Connect(src, ctrl.GetInputPort(name))
        torques[law] = ctrl.GetOutputPort("generalized_force")
    return AddLawSwitch(builder, "object_law", torques, 8), desired.get_output_port()


@dataclass
class GraspDiagram:
    diagram: object
    station: HandStation
    controller_plant: object
    setup: GraspSetup
    loggers: dict
    manipulation: str | None = None
    hooks: list = field(default_factory=list)     # simulate(hooks=): the BH8-280's clutches
    laws: tuple = ()             # the object laws the input port object_law picks from

    @property
    def t_end(self) -> float:
        return self.setup.t_end(self.manipulation is not None)

    def select_law(self, context, law: str) -> None:
        """Fixes the input port object_law of the root ``context`` to ``law``."""
        index = InputPortIndex(self.laws.index(law) + 1)     # 0 is the selector
        self.diagram.GetInputPort("object_law").FixValue(context, index)


GRASP_LOGS = ("state", "object_state", "normal_forces", "contact_forces", "contact_normals",
              "desired_position", "regulated_position", "torque", "phase", "desired_motion",
              "pedestal_state")


def build_grasp_diagram(cfg: Config, setup: GraspSetup, grasp: str = "afim", meshcat=None,
                        manipulation: str | tuple | None = None, log=GRASP_LOGS
                        ) -> GraspDiagram:
    """Approach -> grasp on the pedestal (Fig 8) [-> manipulate (Figs 6-7)].

    Phase 0 (approach): joint HOSM tracks a quintic from rest at 0 to the
    pre-grasp pose (tips ``pregrasp_gap`` off the surface). Phase 1 (grasp, from
    setup.t_grasp): the grip force chain drives the joint HOSM (+ J^T f) with
    the object on its pedestal. Phase 2 (from grasp.takeover_time before the
    pedestal's withdrawal): the object controller (``manipulation``, or
    grasp.hold_controller in the grasp experiment; an object-space registry
    name) holds the object, and with
    ``manipulation`` moves it along X_do(t) from setup.t_manip, its internal
    force from the same chain; a PortSwitch hands it the torque. With
    grasp.hold_controller = "none" the grip chain alone holds it. The
    PhaseSupervisor (discrete state) picks every switch. Disturbance and
    ``uncertainty.mass_scale`` apply throughout. A tuple ``manipulation`` puts
    each of those object laws in the diagram, picked by its input port
    ``object_law`` (GraspDiagram.select_law): experiments.manipulate's
    simulate_manipulations shares their runs up to phase 2.
    """
    laws = (manipulation,) if isinstance(manipulation, str) or manipulation is None \
        else tuple(manipulation)
    manipulation = laws[0]
    if cfg.hand.model == "bh8_280":
        from .bh8_diagrams import build_bh8_grasp_diagram
        return build_bh8_grasp_diagram(cfg, setup, grasp, meshcat, log)
    from .systems.phase_supervisor import PhaseSupervisor
    builder = DiagramBuilder()
    plan = setup.plan
    placement = ObjectPlacement(setup.object_size, plan.p_WO, setup.pedestal_height)
    station = AddHandStation(builder, cfg, placement, meshcat)
    hand_state = station.port("hand_state")
    object_law = laws if manipulation else (None if cfg.grasp.hold_controller == "none"
                                            else cfg.grasp.hold_controller)
    moving = manipulation is not None
    starts = [0.0, setup.t_grasp] + ([setup.takeover(moving)] if object_law else [])
    supervisor = builder.AddNamedSystem("phase_supervisor",
                                        PhaseSupervisor(starts, cfg.plant.time_step))
    controller_plant = make_controller_plant(cfg)
    grip = AddGripForceChain(builder, cfg, setup, grasp, station, controller_plant)
    torque = AddGripServo(builder, cfg, setup, station, grip, supervisor, controller_plant,
                          moving)
    AddPedestalWithdrawal(builder, cfg, setup, station, moving, grip.feedforward_system)
    ports = {"desired_position": grip.desired_position,
             "regulated_position": grip.regulated_position,
             "pedestal_state": station.port("pedestal_state")}
    if object_law:
        obj_torque, ports["desired_motion"] = AddObjectController(
            builder, cfg, setup, object_law, station, grip, controller_plant, torque,
            supervisor, moving)
        torque = AddPhaseSwitch(builder, supervisor, "torque", 8, (torque, torque, obj_torque))
    builder.Connect(torque, station.torque_input())
    ports.update(state=hand_state, torque=station.port("actuator_torque"),
                 phase=supervisor.get_output_port_phase(),
                 **{name: station.port(name) for name in
                    ("object_state", "normal_forces", "contact_forces", "contact_normals")})
    loggers = add_loggers(builder, ports, log, cfg.plant.time_step)
    return GraspDiagram(builder.Build(), station, controller_plant, setup, loggers,
                        manipulation, laws=laws if len(laws) > 1 else ())

"""The wiring, in small ``Add*`` steps: a config and a grasp setup -> a Drake diagram.

Nothing here plans or reads files: the grasp plan and the grip model come in
as a ``GraspSetup`` (bh_drake.grasp_setup), the controllers from the registry
(bh_drake.registry), the plant, sensor and disturbance from the hand station
(bh_drake.station). Experiments choose which ports to log (``log=``).

Joint tracking (Figs 3-5)::

    joint reference -> joint controller --actuation--> station --hand_state--> controller

Grasp and manipulation (Figs 6-8), phases picked by the PhaseSupervisor::

    station.normal_forces -> X_d law (afim | imc) -> ImpedanceFilter
        -> the hand's fingertip reference
        -> [switch: approach | grasp | own state] -> joint HOSM (+ J^T f feed-forward)
        -> [switch: grip | grip | object controller] -> station.actuation

Every size comes from the station's ports (the hand's actuator space); what
differs between hands is asked of the hand (bh_drake.hands), never branched on.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.framework import DiagramBuilder, InputPortIndex
from pydrake.systems.primitives import (
    Adder,
    AffineSystem,
    ConstantVectorSource,
    PortSwitch,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from . import registry
from .config import Config
from .grasp_setup import GraspSetup, object_motion
from .actuator_map import MAP_STATE_INPUT
from .plant import make_controller_plant
from .scenario import Scenario
from .split import AddJoinedLogger, AddSplit
from .station import AddHandStation, ObjectPlacement, Station
from .systems.expected_contact_torque import ExpectedContactTorque
from .systems.impedance_filter import ImpedanceFilter
from .systems.phase_supervisor import PhaseSupervisor
from .trajectories import quintic_rise, quintic_through

PHASES = ("approach", "grasp", "manipulate")


def add_loggers(builder, ports: dict, names, period: float) -> dict:
    """The ports of ``ports`` named in ``names`` logged every ``period`` s (a
    None port, one the station does not have, is not logged), all in one
    VectorLogSink: {name: its log, ``FindLog(context)`` as a sink's}."""
    logged = {name: ports[name] for name in names if ports.get(name) is not None}
    return AddJoinedLogger(builder, "logged_ports", logged, period) if logged else {}


def station_ports(station, names) -> dict:
    """{name: the station's port to log} of those of ``names`` it has (a hand
    interface over LCM has no object_state: the object's pose is not sent)."""
    return {name: station.log_port(name) for name in names if station.has_port(name)}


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


def AddJointServo(builder, scenario: Scenario | Config, name: str, controller_plant,
                  station: Station, desired_state, desired_acceleration,
                  setup: GraspSetup | None = None):
    """The registry's joint controller ``name`` on the station's hand_state, in
    the hand's actuator space; its torque port. The driver's state that
    selects the actuator map goes to a controller that reads it."""
    ctrl = builder.AddNamedSystem(name, registry.make("joint", name, controller_plant,
                                                      scenario, setup))
    builder.Connect(station.port("hand_state"), ctrl.GetInputPort("estimated_state"))
    builder.Connect(desired_state, ctrl.GetInputPort("desired_state"))
    builder.Connect(desired_acceleration, ctrl.GetInputPort("desired_acceleration"))
    ConnectActuatorMapState(builder, station, ctrl)
    return ctrl.GetOutputPort("generalized_force")


def ConnectActuatorMapState(builder, station: Station, system) -> None:
    """The station's port that selects the hand's actuator map
    (ActuatorMap.state_port) into ``system``'s MAP_STATE_INPUT, if it has one."""
    if system.HasInputPort(MAP_STATE_INPUT):
        port = station.model.actuator_map().state_port
        builder.Connect(station.port(port), system.GetInputPort(MAP_STATE_INPUT))


@dataclass
class JointDiagram:
    diagram: object
    station: Station
    controller_plant: object
    loggers: dict = field(default_factory=dict)
    q_target: np.ndarray = None


def build_joint_tracking_diagram(scenario: Scenario | Config, controller: str | None,
                                 replay: tuple | None = None, meshcat=None,
                                 log=("state", "desired_state", "torque"),
                                 add_station=None) -> JointDiagram:
    """Free-space joint tracking (Figs 3-5): reference -> controller -> station.

    The reference is a quintic rise from the hand's home posture
    (``Hand.home_positions``) to its joint targets (``Hand.joint_targets``) in
    its actuator space. ``controller=None`` applies
    zero actuation, or with ``replay=(t, u)`` the logged actuation from a C++
    ``TrajectorySource`` (zero-order hold): the same motion without the
    controller, the benchmark's floor. Loggable (every control step, the
    scenario's: the plant's, or the loop's period): ``state`` [q; v], ``desired_state`` [q_d; v_d] (joint space), ``torque`` (what the
    joint actuators apply, within the effort limits, N m, without the
    disturbance) and ``controller_torque`` (what the controller asked for, in
    the actuator space). ``add_station(builder, scenario, placement, meshcat)``
    stands in for AddHandStation: what the controllers act on (a sampled,
    delayed station, bh_drake.sampled_station; a hand over LCM,
    bh_drake.hardware.interface), with the station's port names.
    """
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    builder = DiagramBuilder()
    station = (add_station or AddHandStation)(builder, sc, None, meshcat)
    hand = station.model
    target, q_target = hand.joint_targets(cfg)
    traj = quintic_rise(hand.actuator_positions(hand.home_positions()), target,
                        cfg.joints.ramp_time, cfg.duration + 1.0)
    ref, acc = AddJointReference(builder, "joint_reference", traj)
    ports = {"state": station.log_port("hand_state"),
             "desired_state": hand.AddJointStateOfActuators(builder, ref),
             "torque": station.log_port("actuator_torque")
             if station.has_port("actuator_torque") else None}
    torque_in = station.torque_input()
    controller_plant = None
    if controller is None:
        torque = _open_loop_torque(builder, torque_in.size(), replay)
    else:
        controller_plant = make_controller_plant(sc)
        torque = AddJointServo(builder, sc, controller, controller_plant, station, ref, acc)
        ports["controller_torque"] = torque
    builder.Connect(torque, torque_in)
    loggers = add_loggers(builder, ports, log, sc.control_step)
    return JointDiagram(builder.Build(), station, controller_plant, loggers, q_target)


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


def AddGripForceChain(builder, scenario: Scenario | Config, setup: GraspSetup, law: str,
                      station: Station, controller_plant) -> GripChain:
    """X_d law -> ImpedanceFilter (eq. 32) -> the hand's fingertip reference
    (Hand.AddFingertipReference), and the ExpectedContactTorque feed-forward of
    the grip the filter asks for (the hand's contact-torque model)."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    g, imp, dt = cfg.grasp, cfg.impedance, sc.control_step
    hand = station.model
    fn = AddInternalForceProjection(builder, setup, station.port("normal_forces"))
    xd_law = builder.AddNamedSystem(f"grasp_{law}", registry.make(
        "grasp", law, controller_plant, sc, setup))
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
    tip = hand.AddFingertipReference(builder, cfg, setup, station)
    for name in ("regulated_position", "regulated_rate", "regulated_acceleration"):
        builder.Connect(filt.GetOutputPort(name), tip.GetInputPort(name))
    ff = builder.AddNamedSystem("expected_contact_torque", ExpectedContactTorque(
        setup.force_basis, setup.force_coefficient_estimate, 3.0 * setup.force_targets,
        load=setup.carried_load, num_joints=hand.num_joints(), **hand.contact_torque_model()))
    builder.Connect(station.port("hand_state"), ff.GetInputPort("estimated_state"))
    builder.Connect(filt.GetOutputPort("regulated_position"),
                    ff.GetInputPort("regulated_position"))
    ConnectActuatorMapState(builder, station, ff)
    feedforward = ff.GetOutputPort("generalized_force") if g.contact_feedforward else None
    return GripChain(xd_law.GetOutputPort("desired_position"),
                     filt.GetOutputPort("regulated_position"), *AddReferenceSplit(builder, tip),
                     feedforward, ff.GetOutputPort("expected_forces"), ff)


def AddReferenceSplit(builder, tip):
    """(desired_state, desired_acceleration) of a fingertip reference, split
    in C++ from its output 0, their concatenation (Hand.AddFingertipReference)."""
    names = ("desired_state", "desired_acceleration")
    parts = AddSplit(builder, "fingertip_reference_split", tip.get_output_port(0),
                     [(name, tip.GetOutputPort(name).size()) for name in names])
    return tuple(parts[name] for name in names)


def AddInternalForceProjection(builder, setup: GraspSetup, normal_forces):
    """F_n -> F_d + D (F_n - F_d): what the grip law sees, the measured forces'
    squeeze in full and the rest damped (D = setup.grip_projection; I for a
    pinch). A static AffineSystem."""
    P = setup.grip_projection
    n = P.shape[0]
    proj = builder.AddNamedSystem("internal_force_projection", AffineSystem(
        A=np.zeros((0, 0)), B=np.zeros((0, n)), f0=np.zeros(0), C=np.zeros((n, 0)), D=P,
        y0=(np.eye(n) - P) @ setup.force_targets))
    builder.Connect(normal_forces, proj.get_input_port())
    return proj.get_output_port()


def AddPedestalWithdrawal(builder, cfg: Config, setup: GraspSetup, station: Station | None,
                          manipulation: bool, grip_feedforward=None) -> None:
    """The pedestal's desired height: raised (0) until the hold ends, then lowered
    grasp.withdraw_depth m by a quintic of grasp.withdraw_time s; the grip's
    feed-forward (if given) takes the object's weight over on the same quintic.
    ``station`` None (a hand over LCM): the support is the driver's, lowered on
    the same schedule there (bh_drake.hardware.driver_sim); only the load share."""
    g = cfg.grasp
    start, end = setup.withdraw_start(manipulation), setup.t_end(manipulation) + 1.0
    if station is not None:
        traj = quintic_rise(np.zeros(1), [-g.withdraw_depth], g.withdraw_time, end, start)
        src = builder.AddNamedSystem("pedestal_schedule", TrajectorySource(traj, 1))
        builder.Connect(src.get_output_port(),
                        station.system.GetInputPort("pedestal_desired_state"))
    if grip_feedforward is not None:
        share = builder.AddNamedSystem("load_share", TrajectorySource(
            quintic_rise(np.zeros(1), np.ones(1), g.withdraw_time, end, start)))
        builder.Connect(share.get_output_port(), grip_feedforward.GetInputPort("load_share"))


@dataclass(frozen=True)
class GraspWiring:
    """What the grasp diagram's later Add* steps share: the scenario, the grasp
    setup, the station, the controllers' hand plant, the PhaseSupervisor and
    whether the object moves (the manipulate experiment)."""
    scenario: Scenario
    setup: GraspSetup
    station: Station
    controller_plant: object
    supervisor: object
    moving: bool

    @property
    def cfg(self) -> Config:
        return self.scenario.cfg


def AddGripServo(builder, w: GraspWiring, grip: GripChain):
    """The joint HOSM on the approach reference (phase 0, a quintic to the
    pre-grasp pose in the hand's actuator space), then on the grip chain's
    (phase 1), plus the grip's J^T f feed-forward; its torque port. In phase 2
    (if the supervisor has it) its torque is not used: it is given its own
    state as reference (zero error, its integral frozen), which also spares
    the fingertip reference's IK every step. Sizes come from the station's
    actuation port."""
    cfg, setup, station, supervisor = w.cfg, w.setup, w.station, w.supervisor
    n = station.torque_input().size()
    hand_state = station.port("hand_state")
    model = station.model
    traj = quintic_through([model.actuator_positions(q)
                            for q in setup.plan.approach(model.home_positions())],
                           cfg.grasp.approach_time, setup.t_end(w.moving) + 1.0)
    approach, approach_acc = AddJointReference(builder, "approach_reference", traj)
    states, accelerations = [approach, grip.desired_state], \
        [approach_acc, grip.desired_acceleration]
    if supervisor.num_phases() > 2:
        zero_acc = builder.AddNamedSystem("zero_acceleration", ConstantVectorSource(np.zeros(n)))
        states.append(hand_state)
        accelerations.append(zero_acc.get_output_port())
    servo = AddJointServo(
        builder, w.scenario, "hosm", w.controller_plant, station,
        AddPhaseSwitch(builder, supervisor, "desired_state", 2 * n, states),
        AddPhaseSwitch(builder, supervisor, "desired_acceleration", n, accelerations), setup)
    if grip.feedforward_torque is None:
        return servo
    grip_torque = builder.AddNamedSystem("grip_torque", Adder(2, n))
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


def AddObjectController(builder, w: GraspWiring, laws, grip: GripChain, previous_torque):
    """The object-space controller, which takes over in phase 2 (just before the
    support's withdrawal), and its desired motion X_do(t) relative to the pose
    it latches then: still, or (``moving``) from setup.t_manip a quintic lift
    and roll. ``laws``: one registry name, or several behind a PortSwitch whose
    selector is the diagram's input port ``object_law`` (GraspDiagram.select_law;
    a run of one of them equals its own diagram's: the others' outputs are not
    read). Returns (its torque port, the desired-motion port)."""
    cfg, setup, station, moving = w.cfg, w.setup, w.station, w.moving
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
               "phase": w.supervisor.get_output_port_phase()}
    laws = (laws,) if isinstance(laws, str) else tuple(laws)
    torques = {}
    for law in laws:
        ctrl = builder.AddNamedSystem(f"object_{law}", registry.make(
            "object", law, w.controller_plant, w.scenario, setup))
        for name, src in sources.items():
            if ctrl.HasInputPort(name):
                builder.Connect(src, ctrl.GetInputPort(name))
        torques[law] = ctrl.GetOutputPort("generalized_force")
    return AddLawSwitch(builder, "object_law", torques, previous_torque.size()), \
        desired.get_output_port()


@dataclass
class GraspDiagram:
    diagram: object
    station: Station
    controller_plant: object
    setup: GraspSetup
    loggers: dict
    manipulation: str | None = None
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
              "pedestal_state", "actuation")


def _object_laws(cfg: Config, manipulation) -> tuple[tuple, object]:
    """(the manipulation laws as a tuple, what the object controller runs: those
    laws, grasp.hold_controller, or None with hold_controller none)."""
    laws = (manipulation,) if isinstance(manipulation, str) or manipulation is None \
        else tuple(manipulation)
    if laws[0]:
        return laws, laws
    return laws, None if cfg.grasp.hold_controller == "none" else cfg.grasp.hold_controller


def _station_log_ports(station: Station) -> dict:
    """The grasp diagram's loggable ports the station has: the object, the
    contacts, the driver's measured outputs, ``state`` (hand_state) and
    ``torque`` (actuator_torque, None on a station without it)."""
    ports = station_ports(station, ("object_state", "normal_forces", "contact_forces",
                                    "contact_normals", *station.measured()))
    logged = station_ports(station, ("hand_state", "actuator_torque"))
    return {**ports, "state": logged["hand_state"], "torque": logged.get("actuator_torque")}


def build_grasp_diagram(scenario: Scenario | Config, setup: GraspSetup, grasp: str = "afim",
                        meshcat=None,
                        manipulation: str | tuple | None = None, log=GRASP_LOGS,
                        add_station=None) -> GraspDiagram:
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
    simulate_manipulations shares their runs up to phase 2. ``add_station``:
    as in build_joint_tracking_diagram; without a pedestal input (a real
    hand's interface) the support is the driver's, not withdrawn from here.
    """
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    laws, object_law = _object_laws(cfg, manipulation)
    manipulation = laws[0]
    builder = DiagramBuilder()
    plan = setup.plan
    placement = ObjectPlacement(setup.object_size, plan.p_WO, setup.pedestal_height)
    station = (add_station or AddHandStation)(builder, sc, placement, meshcat)
    if object_law and not station.model.object_space:
        raise ValueError(f"hand.model={cfg.hand.model} has no object-space control "
                         f"(asked for {object_law})")
    moving = manipulation is not None
    starts = [0.0, setup.t_grasp] + ([setup.takeover(moving)] if object_law else [])
    supervisor = builder.AddNamedSystem("phase_supervisor",
                                        PhaseSupervisor(starts, sc.control_step))
    controller_plant = make_controller_plant(sc)
    grip = AddGripForceChain(builder, sc, setup, grasp, station, controller_plant)
    wiring = GraspWiring(sc, setup, station, controller_plant, supervisor, moving)
    torque = AddGripServo(builder, wiring, grip)
    AddPedestalWithdrawal(builder, cfg, setup, station if station.has_pedestal() else None,
                          moving, grip.feedforward_system)
    ports = {"desired_position": grip.desired_position,
             "regulated_position": grip.regulated_position,
             **station_ports(station, ("pedestal_state",))}
    if object_law:
        obj_torque, ports["desired_motion"] = AddObjectController(
            builder, wiring, object_law, grip, torque)
        torque = AddPhaseSwitch(builder, supervisor, "torque", torque.size(),
                                (torque, torque, obj_torque))
    builder.Connect(torque, station.torque_input())
    ports.update(phase=supervisor.get_output_port_phase(), actuation=torque,
                 **_station_log_ports(station))
    # The driver's measured outputs are logged with the rest (GraspRun.driver_state).
    loggers = add_loggers(builder, ports, (*log, *station.measured()), sc.control_step)
    return GraspDiagram(builder.Build(), station, controller_plant, setup, loggers,
                        manipulation, laws=laws if len(laws) > 1 else ())

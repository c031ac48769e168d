"""The hand interface: everything that differs between hands, in one class.

A hand (``Hand``) owns its model file and geometry, how it is added to a
plant (constraints included), its actuators and their map to the joints, the
driver between its actuation and the plant (added inside the station), its
tip kinematics, its grasp planner and grip checks, the fingertip-reference
system of the grasp chain and the experiments it supports. Code outside
``bh_drake/hands/`` asks the hand (``bh_drake.hands.hand_of(cfg)``) and never
names one.

Sizes come from the hand: its fingers (``fingers()``, one contact each),
its joints (nq, the plant's revolute joints in the plant's order) and its
actuators (m). Coordinates: q (nq, rad); w (m, rad) the actuator coordinates.
A hand whose actuators are its joints (``actuator_map()`` None) has w = q;
otherwise v = T(state) w' and w = P q (``ActuatorMap``). Forces in N, torques
in N m, frames as in bh_drake.plant (W, palm-up: the hand's ``base_link``
welded to the world at its model frame).

``Hand`` is an abstract base: a hand must give ``name``, its model
(``model_text()``) and its fingers (``fingers()``); everything else has a
default computed from its plant (tip kinematics, joint names and limits,
joint targets) or is needed only by the experiments it lists
(``REQUIRED_BY``), checked when the hand is selected (``check_interface``).
"""
from __future__ import annotations

import abc
import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.lcm import LcmPublisherSystem, LcmSubscriberSystem
from pydrake.systems.primitives import MatrixGain

from ..config import Config, ConfigError, DirectDriver
from ..grasp_analysis import coupled_manipulable_subspace, grasp_matrix, internal_forces
from ..grasp_planning import GraspPlan
from ..grip import describe_twists, motion_outside, reach_error
from ..systems.plant_fingertip_reference import PlantFingertipReference

SDF_NS = "{http://drake.mit.edu}"
# Of the effort limit, the share the grip's feed-forward may take; the rest is
# the controllers' while the force rises.
EFFORT_SHARE = 0.8
EXPERIMENTS = ("joints", "grasp", "manipulate")
# What each experiment asks of a hand beyond its model and fingers: the members
# a hand that lists the experiment must define (the base's raise NotImplementedError);
# and, on a hand with an actuator map, the members whose defaults (from the plant,
# one actuator per joint) do not apply.
REQUIRED_BY = {"grasp": ("plan_grasp",), "manipulate": ("plan_grasp",)}
REQUIRED_ON_A_MAP = {"grasp": ("grip_effort", "AddFingertipReference"),
                     "manipulate": ("grip_effort", "AddFingertipReference", "manipulable")}
# joints.target's entries: what a joint of each role is sent to (Hand.joint_roles).
TARGET_ROLES = ("spread", "proximal", "distal")


def utime_of(t: float) -> int:
    """A hand's LCM message stamp (utime, us) for the context time ``t`` (s),
    as Drake's drivers stamp theirs: rounded, so the ticks k / rate of a loop
    map to distinct, increasing stamps."""
    return int(round(t * 1e6))


# The input a system on an actuator map with a state declares for that state
# (ActuatorMap.state_port's value; ConnectActuatorMapState wires it).
MAP_STATE_INPUT = "actuator_map_state"


@dataclass(frozen=True)
class ActuatorMap:
    """Actuator coordinates w of a hand whose actuators are not its joints:
    ``map_of(state)`` -> T (nq x m), v = T w', for the value of the driver's
    output ``state_port`` (``state_size`` entries; None: the map at the
    driver's reset; no state_port: T constant), and ``projection`` P (m x nq),
    w = P q, with P T = I."""
    map_of: Callable
    projection: np.ndarray
    state_port: str = ""
    state_size: int = 0

    @property
    def size(self) -> int:
        return self.projection.shape[0]


class HandLcm(abc.ABC):
    """A hand's driver over LCM (``Hand.lcm()``): its messages, its default
    channels and its two sides, each added in one step. bh_drake.hardware
    owns the processes, the URL and the pace, and asks only this.

    The driver's side (``AddDriver``) returns the ports its log keeps, by
    name; ``motor_torque`` (m, N m), ``motor_mode`` (m, 0 while an actuator
    is idle) and ``bookkeeping`` (5: [last applied command's utime (us),
    commands applied, malformed commands, watchdog trips, time of the first
    command (s, -1 before any)]) are what the driver's metrics read."""

    command_type: type
    status_type: type
    channels: tuple = ("", "")      # (command, status): lcm's when it names none
    # The channel of the fingertip forces, for a driver whose status has none
    # (published beside it; "": the status carries what the grip reads).
    sensor_default: str = ""
    # The experiments that run over it, and why the others do not.
    experiments: tuple = ("joints", "grasp")
    why_not: str = ""
    # The presets of driver-sim and loop-study (the first hand of the table with
    # an LCM driver is their default), and the one loop-study compares retuned.
    preset: str = ""
    retuned_preset: str | None = None

    def command_channel(self, cfg: Config) -> str:
        return cfg.lcm.command_channel or self.channels[0]

    def status_channel(self, cfg: Config) -> str:
        return cfg.lcm.status_channel or self.channels[1]

    def sensor_channel(self, cfg: Config) -> str:
        return cfg.lcm.sensor_channel or self.sensor_default

    def doc_blocks(self, root: Path) -> dict:
        """{block name: body} of docs/hardware.md's blocks that are this hand's
        own, from the measured JSON under ``root`` (the repository); {}: none."""
        return {}

    def echo(self, status) -> int | None:
        """The utime of the last command the driver applied, as ``status``
        echoes it, or None: none applied yet, or a status without an echo
        (then the loop's round trip is not measured)."""
        return None

    @abc.abstractmethod
    def AddDriver(self, builder, cfg: Config, station, lcm) -> dict:
        """The command subscriber -> the driver -> the station's actuation,
        the station's ports -> the status publisher; {name: output port}."""

    @abc.abstractmethod
    def AddInterface(self, builder, cfg: Config, lcm):
        """The Diagram ``hand_interface`` (input ``actuation``, the outputs
        the status carries by the station's port names), added to builder."""

    def AddCommandReceiver(self, builder, cfg: Config, station, lcm, receiver):
        """The command's subscriber -> ``receiver`` (inputs command and
        hand_state, output motor_torque) -> the station's actuation; returns it."""
        sub = builder.AddNamedSystem("command_subscriber", LcmSubscriberSystem.Make(
            self.command_channel(cfg), self.command_type, lcm))
        rx = builder.AddNamedSystem("command_receiver", receiver)
        builder.Connect(sub.get_output_port(), rx.GetInputPort("command"))
        builder.Connect(station.port("hand_state"), rx.GetInputPort("hand_state"))
        builder.Connect(rx.GetOutputPort("motor_torque"), station.torque_input())
        return rx

    def AddStatusPublisher(self, builder, cfg: Config, lcm, sender):
        """``sender`` (its output the status) -> the status published every
        1 / lcm.status_rate s; returns the sender."""
        tx = builder.AddNamedSystem("status_sender", sender)
        pub = builder.AddNamedSystem("status_publisher", LcmPublisherSystem.Make(
            self.status_channel(cfg), self.status_type, lcm,
            publish_period=1.0 / cfg.lcm.status_rate))
        builder.Connect(tx.get_output_port(), pub.get_input_port())
        return tx

    def AddInterfaceOf(self, builder, cfg: Config, lcm, subscriptions, sender):
        """The Diagram ``hand_interface``: each of ``subscriptions``
        (Subscription: the status first, waited for up to lcm.status_wait s at
        initialization) subscribed -> its receiver, whose outputs (names) it
        exports; input ``actuation`` -> ``sender`` -> the command published
        every 1 / lcm.control_rate s. Added to ``builder``, returned."""
        b = DiagramBuilder()
        for i, s in enumerate(subscriptions):
            sub = b.AddNamedSystem(f"{s.name}_subscriber", LcmSubscriberSystem.Make(
                s.channel, s.message_type, lcm,
                wait_for_message_on_initialization_timeout=cfg.lcm.status_wait if i == 0
                else 0.0))
            rx = b.AddNamedSystem(f"{s.name}_receiver", s.receiver)
            b.Connect(sub.get_output_port(), rx.get_input_port())
            for name in s.outputs:
                b.ExportOutput(rx.GetOutputPort(name), name)
        tx = b.AddNamedSystem("command_sender", sender)
        pub = b.AddNamedSystem("command_publisher", LcmPublisherSystem.Make(
            self.command_channel(cfg), self.command_type, lcm,
            publish_period=1.0 / cfg.lcm.control_rate))
        b.Connect(tx.get_output_port(), pub.get_input_port())
        b.ExportInput(tx.get_input_port(), "actuation")
        interface = b.Build()
        interface.set_name("hand_interface")
        return builder.AddSystem(interface)


@dataclass(frozen=True)
class Subscription:
    """One message the controller's side reads (HandLcm.AddInterfaceOf): its
    ``name`` (its systems' prefix), ``channel``, ``message_type``, the
    ``receiver`` that turns it into ports and the ``outputs`` it exports."""
    name: str
    channel: str
    message_type: type
    receiver: object
    outputs: tuple


@dataclass
class Driver:
    """What a hand's driver adds inside the station: the input port the
    station exports as ``actuation`` (the hand's actuator space), its own
    state outputs the station exports by name (e.g. a transmission's state;
    Hand.measured_outputs names those the controllers read), and
    ``after_step(root_context)``, called after every simulator step, for a
    change of state Drake cannot make from inside the diagram (None if the
    driver needs none)."""
    actuation: object
    outputs: dict = field(default_factory=dict)
    after_step: Callable | None = None


@dataclass(frozen=True)
class HandExperiment:
    """An experiment only some hands run (Hand.own_experiments): its command
    line's ``help``, ``run(cfg, out, meshcat)`` returning a run with
    ``metrics``, and ``report(metrics)``, which prints its table."""
    help: str
    run: Callable
    report: Callable


@dataclass
class Finger:
    """One finger: its ``name``, the body its tip is on (``tip_body``, a link
    name of the hand's model), the tip-sphere centre in that body's frame
    (``p_BT``, m) and the sphere's radius (m). A finger is one contact."""
    name: str
    tip_body: str
    p_BT: np.ndarray
    tip_radius: float


def _scale_mass(link, mass_scale: float) -> None:
    """Scales the link's mass; inertias scale with it, the link geometry being
    unchanged, so a scaled model stays consistent."""
    inertial = link.find("inertial")
    mass_el = inertial.find("mass")
    mass_el.text = repr(float(mass_el.text) * mass_scale)
    for el in inertial.find("inertia"):
        el.text = repr(float(el.text) * mass_scale)


def edit_sdf(text: str, mass_scale: float = 1.0, friction: float | None = None,
             resolution_hint: float | None = None,
             point_stiffness: float | None = None, base_link: str = "palm") -> str:
    """A hand's SDF with masses scaled and the fingers' contact set (every link
    but ``base_link``).

    ``friction`` replaces every finger geometry's coefficient so that the pair
    value with an object of the same coefficient is that coefficient (Drake
    combines 2 mu1 mu2 / (mu1 + mu2)). ``resolution_hint`` (m) replaces the
    rigid hydroelastic mesh resolution of the fingers' spheres and capsules;
    ``point_stiffness`` (N/m) is the fingers' point-contact stiffness.
    """
    root = ET.fromstring(text)
    for link in root.iter("link"):
        _scale_mass(link, mass_scale)
        if friction is not None and link.get("name") != base_link:
            for tag in ("mu_dynamic", "mu_static"):
                for el in link.iter(SDF_NS + tag):
                    el.text = repr(float(friction))
        if resolution_hint is not None:
            for el in link.iter(SDF_NS + "mesh_resolution_hint"):
                el.text = repr(float(resolution_hint))
        if point_stiffness is not None:
            for props in link.iter(SDF_NS + "proximity_properties"):
                ET.SubElement(props, SDF_NS + "point_contact_stiffness").text = \
                    repr(float(point_stiffness))
    ET.register_namespace("drake", SDF_NS[1:-1])
    return ET.tostring(root, encoding="unicode")


def check_targets(hand: str, targets, limits) -> None:
    """ConfigError naming the first joints.target[i] outside ``limits`` ((name,
    (low, high)) per target, rad; None: the hand ignores that target)."""
    for i, (t, limit) in enumerate(zip(targets, limits)):
        if limit is None:
            continue
        name, (lo, hi) = limit
        if not lo <= t <= hi:
            raise ConfigError(f"joints.target[{i}]", t, f"the {hand} hand's {name} joint "
                              f"limits [{lo:g}, {hi:g}] rad")


class Hand(abc.ABC):
    """One hand. ``name`` is its hand.model value; ``experiments`` what it
    supports; ``object_space`` whether the object-space controllers
    (manipulate, grasp.hold_controller) drive it; ``base_link`` the link
    welded to the world."""

    name = ""
    experiments = EXPERIMENTS
    object_space = True
    base_link = "palm"
    # m, z in W of the surface the object's pedestal stands on (bh_drake.plant):
    # the palm's top for a hand welded palm-up.
    palm_top = 0.05
    # The hand.driver type whose parameters this hand's driver reads (a hand's
    # module registers its own, config.register_driver_config).
    driver_config_type = DirectDriver
    # The driver's outputs the controllers read (held at a sampled loop's
    # instants like the hand's state) and the grasp logs keep, by port name.
    measured_outputs: tuple = ()

    # --- what every hand must give ---
    @abc.abstractmethod
    def model_text(self) -> str:
        """The hand's SDF (text): its links, revolute joints with limits and
        actuators with effort limits, and collision geometry on the fingers."""

    @abc.abstractmethod
    def fingers(self) -> tuple[Finger, ...]:
        """Its fingers (Finger), one contact each, in the order every
        per-contact vector follows."""

    # --- checked when the hand is selected ---
    def check_interface(self) -> None:
        """ValueError naming what this hand lacks for an experiment it lists,
        or a size that does not fit; bh_drake.hands turns it into one line."""
        if not self.name:
            raise ValueError("a name (the class attribute name)")
        mapped = self.actuator_map() is not None
        for experiment in self.experiments:
            for member in REQUIRED_BY.get(experiment, ()) + \
                    (REQUIRED_ON_A_MAP.get(experiment, ()) if mapped else ()):
                if getattr(type(self), member) is getattr(Hand, member):
                    raise ValueError(f"{member}() (its experiments list {experiment})")
        roles = self.joint_roles()
        if len(roles) != self.num_joints():
            raise ValueError(f"joint_roles() of {self.num_joints()} entries, one per joint "
                             f"(it gives {len(roles)})")
        names = {f.name for f in self.fingers()}
        if len(names) != len(self.fingers()):
            raise ValueError("fingers() with distinct names")

    # --- the model ---
    def sdf_text(self, mass_scale: float = 1.0, friction: float | None = None,
                 resolution_hint: float | None = None,
                 point_stiffness: float | None = None) -> str:
        return edit_sdf(self.model_text(), mass_scale, friction, resolution_hint,
                        point_stiffness, self.base_link)

    # p_W of the base link's origin (m): where its frame is welded, unrotated.
    base_position = (0.0, 0.0, 0.0)

    def add_to_plant(self, plant, mass_scale: float = 1.0, friction: float | None = None,
                     resolution_hint: float | None = None,
                     point_stiffness: float | None = None):
        """Parses the hand into ``plant`` (not finalized), welds its base link
        to the world (palm-up) and sets its joints' default positions to the
        home posture (home_positions); returns its model instance."""
        (hand,) = Parser(plant).AddModelsFromString(self.sdf_text(
            mass_scale, friction, resolution_hint, point_stiffness), "sdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName(self.base_link, hand),
                         RigidTransform(self.base_position))
        for j in map(plant.get_joint, plant.GetJointIndices(hand)):
            if j.num_positions() == 1:
                j.set_default_positions(np.clip(np.zeros(1), j.position_lower_limits(),
                                                j.position_upper_limits()))
        return hand

    def add_constraints(self, plant, hand) -> None:
        """Constraints between the hand's joints in the simulated (discrete)
        plant, not yet finalized (none). The controllers' continuous model has
        none: their coordinates carry the couplings (actuator_map)."""

    def check_config(self, cfg: Config) -> None:
        """What this hand refuses of a config (ConfigError), before any build."""

    @functools.cached_property
    def _model(self) -> "PlantKinematics":
        return PlantKinematics(self)

    def joint_names(self) -> tuple[str, ...]:
        """The plant's revolute joints of the hand, in its order (q's order)."""
        return self._model.joint_names

    def num_joints(self) -> int:
        return len(self.joint_names())

    def num_fingers(self) -> int:
        return len(self.fingers())

    def warm_up(self) -> None:
        """Calls each compiled kernel of this hand's own once (bh_drake.compiled):
        none by default."""

    def tip_radii(self) -> np.ndarray:
        """(n,) each finger's tip-sphere radius (m): the contact stiffness's R."""
        return np.array([f.tip_radius for f in self.fingers()])

    def joint_limits(self) -> np.ndarray:
        """(nq, 2) lower and upper position limits (rad), from the model."""
        return self._model.limits

    def effort_limits(self) -> np.ndarray:
        """(m,) the actuators' effort limits (N m), from the model."""
        return self._model.effort_limits

    def effort_limit(self) -> float | None:
        """The actuators' effort limit (N m) when they share one, else None."""
        limits = np.unique(self.effort_limits())
        return float(limits[0]) if limits.size == 1 else None

    def home_positions(self) -> np.ndarray:
        """q (nq, rad) the experiments start from at rest: each joint at 0, or
        at its nearest limit where 0 is outside them (the plant's default)."""
        lo, hi = self.joint_limits().T
        return np.clip(np.zeros(self.num_joints()), lo, hi)

    def finger_joints(self) -> dict:
        """{finger name: its joints' indices into q, base to tip}: the joints
        between the base link and the finger's tip body."""
        return self._model.finger_joints

    def finger_bodies(self) -> dict:
        """{finger name: the names of its links, base to tip}: the bodies
        between the base link (not included) and its tip body, welded ones too."""
        return self._model.finger_bodies

    # --- actuation ---
    def actuator_map(self) -> ActuatorMap | None:
        """None: one actuator per joint, in joint order."""
        return None

    def num_actuators(self) -> int:
        m = self.actuator_map()
        return self.num_joints() if m is None else m.size

    def actuator_positions(self, q) -> np.ndarray:
        """w (rad) of joint angles q."""
        m = self.actuator_map()
        q = np.asarray(q, float)
        return q.copy() if m is None else m.projection @ q

    def AddDriver(self, builder, cfg: Config, plant, hand, joint_torque) -> Driver:
        """The driver inside the station (``builder``): actuation -> the joint
        torques into the input port ``joint_torque`` (nq, N m, before the
        effort limits). Here the actuation is the joint torque; no state."""
        return Driver(joint_torque)

    def AddJointStateOfActuators(self, builder, actuator_state):
        """[q; v] (2 nq) of an actuator-space state port [w; w'] (the same port
        when the actuators are the joints)."""
        m = self.actuator_map()
        if m is None:
            return actuator_state
        gain = builder.AddNamedSystem("joint_state_of_actuators", MatrixGain(
            np.kron(np.eye(2), m.map_of(None))))
        builder.Connect(actuator_state, gain.get_input_port())
        return gain.get_output_port()

    # --- the joints experiment ---
    def joint_roles(self) -> tuple[int | None, ...]:
        """Per joint, the entry of joints.target ([spread, proximal, distal],
        TARGET_ROLES) it is sent to, None for 0. By default along each finger
        from the base: the last joint distal, the first spread when the finger
        has three or more, the others proximal."""
        roles = [None] * self.num_joints()
        for joints in self.finger_joints().values():
            n = len(joints)
            for i, j in enumerate(joints):
                roles[j] = 2 if i == n - 1 else 1 if i == n - 2 or n > 3 and i > 0 else 0
        return tuple(roles)

    def figure_joints(self) -> dict:
        """The joints the paper's Figs 3-5 show, as (index into q, name) lists:
        ``fig3`` the first finger's spread and each finger's proximal joint,
        ``fig4`` the second finger's spread and each finger's distal joint,
        ``fig5`` the last finger's joints (its torques), with ``fig5_finger``
        its name; ``fig3_spread``, ``fig4_spread`` whether a spread is shown.
        By joint_roles; a finger without a spread adds none."""
        names, roles = self.joint_names(), self.joint_roles()
        chains = list(self.finger_joints().values())

        def first(chain, role):
            return [(j, names[j]) for j in chain if roles[j] == role][:1]
        spread = [first(c, 0) for c in chains[:2]] + [[], []]
        return {"fig3": spread[0] + [p for c in chains for p in first(c, 1)],
                "fig4": spread[1] + [p for c in chains for p in first(c, 2)],
                "fig3_spread": bool(spread[0]), "fig4_spread": bool(spread[1]),
                "fig5": [(j, names[j]) for j in chains[-1]],
                "fig5_finger": self.fingers()[-1].name}

    def joint_targets(self, cfg: Config) -> tuple[np.ndarray, np.ndarray]:
        """(w target, q target (nq)) of joints.target: each joint at the
        entry of its role (joint_roles)."""
        target = np.asarray(cfg.joints.target, float)
        q = np.array([0.0 if r is None else target[r] for r in self.joint_roles()])
        return self.actuator_positions(q), q

    def check_joint_targets(self, cfg: Config) -> None:
        """ConfigError naming joints.target[i] if a joint of its role would go
        beyond that joint's limits (the model's)."""
        roles, limits = self.joint_roles(), self.joint_limits()
        names = self.joint_names()
        for i, t in enumerate(cfg.joints.target):
            for j in (j for j, r in enumerate(roles) if r == i):
                lo, hi = limits[j]
                if not lo <= t <= hi:
                    raise ConfigError(f"joints.target[{i}]", t, f"the {self.name} hand's "
                                      f"{names[j]} limits [{lo:g}, {hi:g}] rad")

    # --- kinematics ---
    def tip_centers(self, q) -> np.ndarray:
        """Tip-sphere centres p_WT (n_fingers x 3, m, W) at joint angles q."""
        return self._model.tip_centers(q)

    def tip_jacobians(self, q) -> np.ndarray:
        """Their Jacobians (n_fingers x 3 x nq, m/rad) in q."""
        return self._model.tip_jacobians(q)

    def object_contacts(self, q, p_WC, n_W, m_W, n_plan):
        """The object law's contacts (eq. 12, 17-20) at joint angles q: p_WC,
        n, m (n_fingers x 3: m, unit, N m, W) from the contact sensor's
        (3 n_fingers each), a finger touching nothing this step at its planned
        push n_plan (n_fingers x 3) on its tip sphere, with no moment; then J
        (3 n_fingers x nq), each point's Jacobian taken fixed on its tip body,
        and J_w (3 n_fingers x nq), those bodies' angular-velocity Jacobians.
        By default from the hand's plant."""
        n = self.num_fingers()
        p_c, n_c = np.array(p_WC, float).reshape(n, 3), np.array(n_W, float).reshape(n, 3)
        m_c = np.array(m_W, float).reshape(n, 3)
        idle = ~n_c.any(axis=1)
        if idle.any():
            radii = self.tip_radii()
            n_c[idle] = np.asarray(n_plan, float)[idle]
            p_c[idle] = self.tip_centers(q)[idle] + radii[idle, None] * n_c[idle]
            m_c[idle] = 0.0
        J, J_w = self._model.contact_jacobians(q, p_c)
        return p_c, n_c, m_c, J, J_w

    def check_span(self, shape: str, size) -> None:
        """ConfigError at once if the object cannot be grasped for its size
        (none here: the planner refuses what it cannot plan)."""

    # --- grasping (REQUIRED_BY) ---
    def plan_grasp(self, cfg: Config, size) -> tuple[GraspPlan, float]:
        """(plan, pedestal height) of cfg's object of dimensions ``size``;
        ConfigError naming the key that makes it ungraspable."""
        raise NotImplementedError

    def check_grip(self, cfg: Config, plan: GraspPlan, targets) -> None:
        """ConfigError if the grip at ``targets`` (n_fingers, N) exceeds what
        the hand's actuators (and driver) carry. By default: grip_effort of the
        planned internal forces at the targets, naming the largest F_d within."""
        G = grasp_matrix(plan.p_WC, plan.p_WO)
        effort = float(self.grip_effort(cfg, plan, internal_forces(G, plan.n_W, targets))[0])
        if effort > 1.0:
            raise ConfigError("grasp.desired_force", cfg.grasp.desired_force,
                              f"at most {cfg.grasp.desired_force / effort:.3g} N for this "
                              f"grasp (its joint torques at the touch pose reach "
                              f"{effort:.2f} x {EFFORT_SHARE:.0%} of the effort limits)")

    def grip_effort(self, cfg: Config, plan: GraspPlan, forces) -> np.ndarray:
        """(k,) per row of contact forces ``forces`` (k x 3 n_fingers, N, W) at
        the touch pose: the largest of the actuators' torques as a share of
        what the grip may take of them (check_grip refuses above 1). By
        default J^T f on the tip Jacobians at q_touch, one actuator per joint."""
        self._direct("grip_effort")
        J = self.tip_jacobians(plan.q_touch).reshape(-1, self.num_joints())
        torques = np.atleast_2d(np.asarray(forces, float)) @ J
        return np.max(np.abs(torques) / (EFFORT_SHARE * self.effort_limits()), axis=1)

    def manipulable(self, plan: GraspPlan) -> np.ndarray:
        """(6, k) orthonormal basis of the object twists the grasp can produce.
        By default those its joints can make on the tip Jacobians at q_touch
        without breaking contact (grasp_analysis.coupled_manipulable_subspace)."""
        self._direct("manipulable")
        J = self.tip_jacobians(plan.q_touch).reshape(-1, self.num_joints())
        return coupled_manipulable_subspace(grasp_matrix(plan.p_WC, plan.p_WO), J)[0]

    def _direct(self, member: str) -> None:
        """NotImplementedError unless the actuators are the joints: a default
        below needs no actuator map."""
        if self.actuator_map() is not None:
            raise NotImplementedError(f"{member}() on a hand with an actuator map")

    def check_experiment(self, cfg: Config, experiment: str, setup) -> None:
        """ConfigError if this hand cannot run ``experiment`` with cfg: one it
        does not list, or an object-space hold on a hand without object-space
        control."""
        self.check_runs(cfg, experiment)
        if experiment == "manipulate":
            self.check_motion(cfg, setup)
        if experiment == "grasp" and not self.object_space and \
                cfg.grasp.hold_controller != "none":
            raise ConfigError("grasp.hold_controller", cfg.grasp.hold_controller,
                              f"none on hand.model={cfg.hand.model}: it has no "
                              "object-space controller")

    def check_motion(self, cfg: Config, setup) -> None:
        """ConfigError naming manipulation.lift or .roll if the manipulate
        motion leaves the grasp's manipulable twists, or carries its tips out of
        the hand's joints (grip.reach_error: the largest part it reaches)."""
        missing = motion_outside(cfg, setup.manipulable)
        if missing:
            key, value, name = missing[0]
            raise ConfigError(key, value, f"0 for this {setup.plan.geometry} grasp: its "
                              f"manipulable twists {describe_twists(setup.manipulable)} "
                              f"(m/s, rad/s at the object's centre) leave out the {name}")
        error = reach_error(self, cfg, setup.plan)
        if error is not None:
            raise error

    def check_runs(self, cfg: Config, experiment: str) -> None:
        """ConfigError naming hand.model if ``experiment`` is not one it lists
        (checked before any grasp is planned)."""
        if experiment not in self.experiments:
            raise ConfigError("hand.model", cfg.hand.model,
                              f"a hand that runs {experiment} (this one runs "
                              f"{', '.join(self.experiments)})")

    def AddFingertipReference(self, builder, cfg: Config, setup, station):
        """The system that turns X_r (n_fingers, m along each push) into the
        joint controller's references in actuator space; returns it (its
        inputs regulated_position, regulated_rate, regulated_acceleration; its
        outputs desired_state [w; w'] and desired_acceleration w'', and, as
        output 0, their concatenation, which the diagram splits in C++). By
        default the tip IK on the hand's plant (PlantFingertipReference), one
        actuator per joint."""
        self._direct("AddFingertipReference")
        g, plan = cfg.grasp, setup.plan
        return builder.AddNamedSystem("fingertip_reference", PlantFingertipReference(
            self.tip_centers, self.tip_jacobians, plan.q_touch, plan.p_WT_touch, plan.n_W,
            (-2 * g.pregrasp_gap, setup.press_depth), self.joint_limits()))

    def own_experiments(self) -> dict:
        """{name: HandExperiment} of the experiments only this hand runs (its
        ``experiments`` beyond EXPERIMENTS); the command line gives each a
        subcommand, run on the first hand of the table that has it."""
        return {}

    def claims_block(self, doc: dict) -> str | None:
        """docs/hands.md's table of the paper's claims on this hand, from ``doc``
        (docs/hands/MODEL_claims.json, a benchmarks/ script's output); None: no
        table of its own."""
        return None

    def lcm(self) -> HandLcm | None:
        """The hand's LCM messages and their wiring (bh_drake.hardware: its
        driver's command and status), or None: this hand has no driver over LCM."""
        return None

    def contact_torque_model(self) -> dict:
        """Keyword arguments of ExpectedContactTorque for this hand: by default
        its tip Jacobians on its plant (tip_jacobians), joint torques."""
        return {"tip_jacobians": self.tip_jacobians}


class PlantKinematics:
    """A hand's facts read from a plant of its model (continuous, palm welded
    palm-up): joint names, limits and effort limits, each finger's joints,
    and the tip-sphere centres p_WT (n x 3, m, W) and their Jacobians
    (n x 3 x nq, m/rad) at joint angles q."""

    def __init__(self, hand: Hand):
        plant = MultibodyPlant(0.0)
        model = hand.add_to_plant(plant)
        plant.Finalize()
        self._plant, self._ctx = plant, plant.CreateDefaultContext()
        joints = [plant.get_joint(j) for j in plant.GetJointIndices(model)
                  if plant.get_joint(j).num_velocities() == 1]
        self.joint_names = tuple(j.name() for j in joints)
        self.limits = np.array([[j.position_lower_limits()[0], j.position_upper_limits()[0]]
                                for j in joints])
        self.effort_limits = np.array([plant.get_joint_actuator(a).effort_limit()
                                       for a in plant.GetJointActuatorIndices(model)])
        fingers = hand.fingers()
        self._frames = [plant.GetBodyByName(f.tip_body, model).body_frame() for f in fingers]
        self._p = [np.asarray(f.p_BT, float) for f in fingers]
        chains = {f.name: self._chain(f.tip_body, model) for f in fingers}
        by_child = {j.child_body().index(): i for i, j in enumerate(joints)}
        self.finger_joints = {name: tuple(by_child[b] for b in chain if b in by_child)
                              for name, chain in chains.items()}
        self.finger_bodies = {name: tuple(plant.get_body(b).name() for b in chain)
                              for name, chain in chains.items()}

    def _chain(self, body_name: str, model) -> list:
        """The body indices from the base link (not included) out to the body."""
        plant = self._plant
        parent_of = {j.child_body().index(): j.parent_body().index()
                     for j in map(plant.get_joint, plant.GetJointIndices(model))}
        base = plant.world_body().index()
        chain, body = [], plant.GetBodyByName(body_name, model).index()
        while body in parent_of and parent_of[body] != base:
            chain.append(body)
            body = parent_of[body]
        return list(reversed(chain))

    def _set(self, q) -> bool:
        q = np.asarray(q, float)
        if not np.isfinite(q).all():
            # A diverged controller state: NaN reaches the plant, whose monitor
            # stops the run with its message (the plant would abort the process).
            return False
        self._plant.SetPositions(self._ctx, q)
        return True

    def tip_centers(self, q) -> np.ndarray:
        if not self._set(q):
            return np.full((len(self._frames), 3), np.nan)
        world = self._plant.world_frame()
        return np.array([self._plant.CalcPointsPositions(self._ctx, f, p, world)[:, 0]
                         for f, p in zip(self._frames, self._p)])

    def contact_jacobians(self, q, p_WC):
        """(J, J_w), each (3n x nq): the points p_WC (n x 3, m, W), each taken
        fixed on its finger's tip body, and those bodies' angular velocities."""
        nq = len(q)
        if not self._set(q):
            return np.full((3 * len(self._frames), nq), np.nan), \
                np.full((3 * len(self._frames), nq), np.nan)
        plant, world, ctx = self._plant, self._plant.world_frame(), self._ctx
        J, J_w = [], []
        for f, p in zip(self._frames, np.asarray(p_WC, float)):
            p_B = f.CalcPoseInWorld(ctx).inverse().multiply(p)
            J.append(plant.CalcJacobianTranslationalVelocity(
                ctx, JacobianWrtVariable.kV, f, p_B, world, world))
            J_w.append(plant.CalcJacobianAngularVelocity(
                ctx, JacobianWrtVariable.kV, f, world, world))
        return np.vstack(J), np.vstack(J_w)

    def tip_jacobians(self, q) -> np.ndarray:
        if not self._set(q):
            return np.full((len(self._frames), 3, len(q)), np.nan)
        world = self._plant.world_frame()
        return np.array([self._plant.CalcJacobianTranslationalVelocity(
            self._ctx, JacobianWrtVariable.kQDot, f, p, world, world)
            for f, p in zip(self._frames, self._p)])

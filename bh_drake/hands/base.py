"""The hand interface: everything that differs between hands, in one class.

A hand (``Hand``) owns its model file and geometry, how it is added to a
plant (constraints included), its actuators and their map to the joints, the
driver between its actuation and the plant (added inside the station), its
tip kinematics, its grasp planner and grip checks, the fingertip-reference
system of the grasp chain and the experiments it supports. Code outside
``bh_drake/hands/`` asks the hand (``bh_drake.hands.hand_of(cfg)``) and never
names one.

Coordinates: q (nq, rad) are the plant's joint angles in its order
(kinematics.JOINT_NAMES); w (m, rad) the actuator coordinates. A hand whose
actuators are its joints (``actuator_map()`` None) has w = q; otherwise
v = T(engaged) w' and w = P q (``ActuatorMap``). Forces in N, torques in N m,
frames as in bh_drake.plant (W, palm-up).

The base class is the paper's kind of hand: one actuator per joint, no clutch,
no constraints; a subclass overrides what differs.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from pydrake.multibody.parsing import Parser
from pydrake.systems.primitives import ConstantVectorSource, MatrixGain

from .. import kinematics as kin
from ..config import Config, ConfigError
from ..grasp_planning import GraspPlan
from ..resources import model_text

SDF_NS = "{http://drake.mit.edu}"
# Of the effort limit, the share the grip's feed-forward may take; the rest is
# the controllers' while the force rises.
EFFORT_SHARE = 0.8
EXPERIMENTS = ("joints", "grasp", "manipulate")


def utime_of(t: float) -> int:
    """A hand's LCM message stamp (utime, us) for the context time ``t`` (s),
    as Drake's drivers stamp theirs: rounded, so the ticks k / rate of a loop
    map to distinct, increasing stamps."""
    return int(round(t * 1e6))


@dataclass(frozen=True)
class ActuatorMap:
    """Actuator coordinates w of a hand whose actuators are not its joints:
    ``map_of(engaged)`` -> T (nq x m), v = T w' for the 3 clutch states, and
    ``projection`` P (m x nq), w = P q, with P T = I."""
    map_of: Callable
    projection: np.ndarray

    @property
    def size(self) -> int:
        return self.projection.shape[0]


@dataclass
class Driver:
    """What a hand's driver adds inside the station: the input port the
    station exports as ``actuation`` (the hand's actuator space), the clutch
    state it exports as ``clutch_engaged`` (3: 1 engaged), more outputs to
    export by name, and ``after_step(root_context)``, called after every
    simulator step, for a change of state Drake cannot make from inside the
    diagram (None if the driver needs none)."""
    actuation: object
    clutch_engaged: object
    outputs: dict = field(default_factory=dict)
    after_step: Callable | None = None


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
             point_stiffness: float | None = None) -> str:
    """A hand's SDF with masses scaled and the fingers' contact set.

    ``friction`` replaces every finger geometry's coefficient so that the pair
    value with an object of the same coefficient is that coefficient (Drake
    combines 2 mu1 mu2 / (mu1 + mu2)). ``resolution_hint`` (m) replaces the
    rigid hydroelastic mesh resolution of the fingers' spheres and capsules;
    ``point_stiffness`` (N/m) is the fingers' point-contact stiffness.
    """
    root = ET.fromstring(text)
    for link in root.iter("link"):
        _scale_mass(link, mass_scale)
        if friction is not None and link.get("name") != "palm":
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


class Hand:
    """One hand. ``name`` is its hand.model value; ``model_file`` its SDF in
    bh_drake.models (or override ``model_text``); ``geometry`` its lengths and
    limits; ``experiments`` what it supports; ``object_space`` whether the
    object-space controllers (manipulate, grasp.hold_controller) drive it."""

    name = ""
    model_file = ""
    geometry = kin.PAPER
    experiments = EXPERIMENTS
    object_space = True

    # --- the model ---
    def model_text(self) -> str:
        return model_text(self.model_file)

    def sdf_text(self, mass_scale: float = 1.0, friction: float | None = None,
                 resolution_hint: float | None = None,
                 point_stiffness: float | None = None) -> str:
        return edit_sdf(self.model_text(), mass_scale, friction, resolution_hint,
                        point_stiffness)

    def add_to_plant(self, plant, mass_scale: float = 1.0, friction: float | None = None,
                     resolution_hint: float | None = None,
                     point_stiffness: float | None = None):
        """Parses the hand into ``plant`` (not finalized) and welds its palm to
        the world (palm-up); returns its model instance."""
        (hand,) = Parser(plant).AddModelsFromString(self.sdf_text(
            mass_scale, friction, resolution_hint, point_stiffness), "sdf")
        plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("palm", hand))
        return hand

    def add_constraints(self, plant, hand) -> None:
        """Constraints between the hand's joints in the simulated (discrete)
        plant, not yet finalized (none). The controllers' continuous model has
        none: their coordinates carry the couplings (actuator_map)."""

    def check_config(self, cfg: Config) -> None:
        """What this hand refuses of a config (ConfigError), before any build."""

    # --- actuation ---
    def actuator_map(self) -> ActuatorMap | None:
        """None: one actuator per joint, in joint order."""
        return None

    def num_actuators(self) -> int:
        m = self.actuator_map()
        return kin.NUM_JOINTS if m is None else m.size

    def actuator_positions(self, q) -> np.ndarray:
        """w (rad) of joint angles q."""
        m = self.actuator_map()
        q = np.asarray(q, float)
        return q.copy() if m is None else m.projection @ q

    def AddDriver(self, builder, cfg: Config, plant, hand, joint_torque) -> Driver:
        """The driver inside the station (``builder``): actuation -> the joint
        torques into the input port ``joint_torque`` (8, N m, before the effort
        limits). Here the actuation is the joint torque; no clutch."""
        clutch = builder.AddNamedSystem("clutch_state", ConstantVectorSource(np.ones(3)))
        return Driver(joint_torque, clutch.get_output_port())

    def AddJointStateOfActuators(self, builder, actuator_state):
        """[q; v] (2 nq) of an actuator-space state port [w; w'] (the same port
        when the actuators are the joints)."""
        m = self.actuator_map()
        if m is None:
            return actuator_state
        gain = builder.AddNamedSystem("joint_state_of_actuators", MatrixGain(
            np.kron(np.eye(2), m.map_of((True, True, True)))))
        builder.Connect(actuator_state, gain.get_input_port())
        return gain.get_output_port()

    # --- the joints experiment ---
    def joint_targets(self, cfg: Config) -> tuple[np.ndarray, np.ndarray]:
        """(w target, q target (8)) of joints.target [sp, q2, q3] (rad): each
        finger's spread, proximal and distal (F3 has no spread)."""
        sp, q2, q3 = cfg.joints.target
        q = np.zeros(kin.NUM_JOINTS)
        q[list(kin.FINGER_JOINTS["f1"])] = [sp, q2, q3]
        q[list(kin.FINGER_JOINTS["f2"])] = [sp, q2, q3]
        q[list(kin.FINGER_JOINTS["f3"])] = [q2, q3]
        return q, q

    def check_joint_targets(self, cfg: Config) -> None:
        """ConfigError naming joints.target[i] if it is beyond this hand's joint
        limits: [sp, q2, q3] against the spread, proximal and distal limits."""
        g = self.geometry
        limits = (("spread", g.lim_spread), ("proximal", g.lim_prox), ("distal", g.lim_dist))
        check_targets(self.name, cfg.joints.target, limits)

    # --- kinematics ---
    def tip_centers(self, q) -> np.ndarray:
        """Tip-sphere centres p_WT (3 x 3, m, W) at joint angles q."""
        raise NotImplementedError

    def tip_jacobians(self, q) -> np.ndarray:
        """Their Jacobians (3 x 3 x nq, m/rad) in q."""
        raise NotImplementedError

    def max_span(self) -> float:
        """The largest distance (m) across the object between opposing contacts:
        the proximal joints of opposing fingers are 2 (finger_y + l_knuckle)
        apart and the tips, curled inward, push from inside that span."""
        g = self.geometry
        return 2 * (g.finger_y + g.l_knuckle) - 2 * g.tip_radius

    def check_span(self, shape: str, size) -> None:
        """ConfigError at once if the object is wider, across every grasp of its
        shape, than opposing fingertips can close on."""
        across = min(size[:2]) if shape == "box" else 2 * size[0]
        if across > self.max_span():
            raise ConfigError("object.size", list(size),
                              f"an object at most {self.max_span():.2f} m across between "
                              f"opposing fingers (this {shape} is {across:.3f} m)")

    # --- grasping ---
    def plan_grasp(self, cfg: Config, size) -> tuple[GraspPlan, float]:
        """(plan, pedestal height) of cfg's object of dimensions ``size``;
        ConfigError naming the key that makes it ungraspable."""
        raise NotImplementedError

    def check_grip(self, cfg: Config, plan: GraspPlan, targets) -> None:
        """ConfigError if the grip at ``targets`` (3, N) exceeds what the hand's
        actuators (and clutches) carry."""
        raise NotImplementedError

    def grip_effort(self, cfg: Config, plan: GraspPlan, forces) -> np.ndarray:
        """(k,) per row of contact forces ``forces`` (k x 9, N, W) at the touch
        pose: the largest of the actuators' torques as a share of what the grip
        may take of them (check_grip refuses above 1)."""
        raise NotImplementedError

    def manipulable(self, plan: GraspPlan) -> np.ndarray:
        """(6, k) orthonormal basis of the object twists the grasp can produce."""
        raise NotImplementedError

    def check_experiment(self, cfg: Config, experiment: str, setup) -> None:
        """ConfigError if this hand cannot run ``experiment`` with cfg."""
        if experiment not in self.experiments:
            raise ConfigError("hand.model", cfg.hand.model,
                              f"a hand that runs {experiment} (this one runs "
                              f"{', '.join(self.experiments)})")

    def AddFingertipReference(self, builder, cfg: Config, setup, station):
        """The system that turns X_r (3, m along each push) into the joint
        controller's references in actuator space; returns it (its inputs
        regulated_position, regulated_rate, regulated_acceleration; its
        outputs desired_state [w; w'] and desired_acceleration w'', and, as
        output 0, their concatenation, which the diagram splits in C++)."""
        raise NotImplementedError

    def own_experiments(self) -> dict:
        """{name: run(cfg, out, meshcat)} of the experiments only this hand runs
        (its ``experiments`` beyond EXPERIMENTS)."""
        return {}

    def lcm(self):
        """The hand's LCM messages and their wiring (bh_drake.hardware: its
        driver's command and status, e.g. bh_drake/hands/bh8_280/lcm_wiring.py),
        or None: this hand has no driver over LCM."""
        return None

    def contact_torque_model(self) -> dict:
        """Keyword arguments of ExpectedContactTorque for this hand ({}: the
        paper's analytic Jacobians, joint torques)."""
        return {}

"""A hand's model, the first of the interface's jobs (bh_drake.hand_interface.base):
its SDF and fingers, how it is added to a plant, and what is read from that
plant (joint names, limits, effort limits, each finger's joints and links, the
tip-sphere centres p_WT (n x 3, m, W) and their Jacobians (n x 3 x nq, m/rad),
the object law's contact Jacobians), and its actuators' map to the joints.
Sizes come from the hand: n fingers (one contact each), nq joints, m actuators.
It imports numpy, pydrake and bh_drake.actuator_map (a leaf) only."""
from __future__ import annotations

import abc
import functools
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable

from ..actuator_map import ActuatorMap

SDF_NS = "{http://drake.mit.edu}"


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


class HandModel(abc.ABC):
    """A hand's model: ``name`` its hand.model value, ``base_link`` the link
    welded to the world at ``base_position``; what every hand must give
    (``model_text``, ``fingers``) and what the plant gives the rest."""

    name = ""
    base_link = "palm"
    # m, z in W of the surface the object's pedestal stands on (bh_drake.plant):
    # the palm's top for a hand welded palm-up.
    palm_top = 0.05

    # p_W of the base link's origin (m): where its frame is welded, unrotated.
    base_position = (0.0, 0.0, 0.0)

    @abc.abstractmethod
    def model_text(self) -> str:
        """The hand's SDF (text): its links, revolute joints with limits and
        actuators with effort limits, and collision geometry on the fingers."""

    @abc.abstractmethod
    def fingers(self) -> tuple[Finger, ...]:
        """Its fingers (Finger), one contact each, in the order every
        per-contact vector follows."""

    def sdf_text(self, mass_scale: float = 1.0, friction: float | None = None,
                 resolution_hint: float | None = None,
                 point_stiffness: float | None = None) -> str:
        return edit_sdf(self.model_text(), mass_scale, friction, resolution_hint,
                        point_stiffness, self.base_link)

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


class PlantKinematics:
    """A hand's facts read from a plant of its model (continuous, palm welded
    palm-up): joint names, limits and effort limits, each finger's joints,
    and the tip-sphere centres p_WT (n x 3, m, W) and their Jacobians
    (n x 3 x nq, m/rad) at joint angles q."""

    def __init__(self, hand: HandModel):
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

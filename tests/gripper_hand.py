"""A two-finger gripper written from bh_drake's hand interface alone: two
fingers of two joints each facing each other across y, its SDF generated
here, its grasp planned here for a box squeezed across its y faces. Its tip
kinematics, fingertip IK reference, contact-torque Jacobians, grip checks
and manipulable subspace are the interface's plant-based defaults. Nothing
of the Barrett hand is imported. Selected as
``hand.model=tests.gripper_hand:GripperHand``.

Frames: the palm frame is the model frame, z up, palm top at z = PALM_TOP;
each finger's links run along +z at zero angles, and closing (positive
angles) curls its tip towards y = 0. Units: SI."""
from __future__ import annotations

import numpy as np

from bh_drake.config import ConfigError
from bh_drake.grasp_planning import GraspPlan, balanced_force_ratio, object_half_height, \
    pressure_depth
from bh_drake.hands.base import Finger, Hand

try:                        # as tests.NAME (a dotted hand.model) or from tests/
    from tests.sdf_parts import inertial
except ImportError:
    from sdf_parts import inertial

PALM_TOP = 0.05                  # m (the pedestal stands on this height)
BASE_Y = 0.05                    # m, each finger's base at y = +-BASE_Y
LINKS = (0.06, 0.04)             # m, proximal and distal
LINK_MASS = (0.05, 0.03)         # kg
LINK_RADIUS, TIP_RADIUS = 0.007, 0.01   # m
EFFORT = 1.0                     # N m
LIMITS = (-0.6, 1.6)             # rad, both joints
PEDESTAL = 0.06                  # m above the palm top
SEED = np.array([-0.2, 1.2])     # rad: the claw (proximal out, distal in)
# (name, base y, flexion axis): positive angles curl the tip towards y = 0.
FINGERS = (("left", BASE_Y, "1 0 0"), ("right", -BASE_Y, "-1 0 0"))


def _collision(name: str, pose: str, geometry: str) -> str:
    return (f"<visual name='{name}_visual'><pose>{pose}</pose>{geometry}</visual>"
            f"<collision name='{name}'><pose>{pose}</pose>{geometry}"
            f"<drake:proximity_properties><drake:rigid_hydroelastic/>"
            f"<drake:mesh_resolution_hint>0.005</drake:mesh_resolution_hint>"
            f"<drake:mu_dynamic>1.0</drake:mu_dynamic><drake:mu_static>1.0</drake:mu_static>"
            f"</drake:proximity_properties></collision>")


def _finger(name: str, y: float, axis: str) -> str:
    out, parent, z = [], "palm", PALM_TOP
    for part, length, mass in zip(("proximal", "distal"), LINKS, LINK_MASS):
        link = f"{name}_{part}_link"
        body = _collision(f"{link}_capsule", f"0 0 {length / 2} 0 0 0",
                          f"<geometry><capsule><radius>{LINK_RADIUS}</radius><length>"
                          f"{length}</length></capsule></geometry>")
        if part == "distal":
            body += _collision(f"{link}_tip", f"0 0 {length} 0 0 0",
                               f"<geometry><sphere><radius>{TIP_RADIUS}</radius></sphere>"
                               "</geometry>")
        out += [f"<link name='{link}'><pose>0 {y} {z} 0 0 0</pose>"
                f"{inertial(mass, length)}{body}</link>",
                f"<joint name='{name}_{part}' type='revolute'><parent>{parent}</parent>"
                f"<child>{link}</child><axis><xyz>{axis}</xyz><limit><lower>{LIMITS[0]}"
                f"</lower><upper>{LIMITS[1]}</upper><effort>{EFFORT}</effort><velocity>10"
                f"</velocity></limit><dynamics><damping>0.01</damping></dynamics></axis></joint>"]
        parent, z = link, z + length
    return "".join(out)


def sdf_text() -> str:
    palm = (f"<link name='palm'>{inertial(0.3, PALM_TOP)}<visual name='palm_visual'>"
            f"<pose>0 0 {PALM_TOP / 2} 0 0 0</pose><geometry><box><size>0.06 0.14 {PALM_TOP}"
            f"</size></box></geometry></visual></link>")
    return (f"<?xml version='1.0'?><sdf version='1.9' xmlns:drake='http://drake.mit.edu'>"
            f"<model name='gripper'>{palm}{''.join(_finger(*f) for f in FINGERS)}</model></sdf>")


class GripperHand(Hand):
    """Two fingers of two joints facing each other, one actuator per joint."""

    name = "gripper"
    experiments = ("joints", "grasp")
    # Four joints move its two contacts' six rows: no 6-D object motion to control.
    object_space = False
    base_link = "palm"

    def model_text(self) -> str:
        return sdf_text()

    def fingers(self) -> tuple[Finger, ...]:
        return tuple(Finger(name, f"{name}_distal_link", np.array([0.0, 0.0, LINKS[1]]),
                            TIP_RADIUS) for name, *_ in FINGERS)

    def joint_roles(self) -> tuple[int, ...]:
        return (1, 2) * len(FINGERS)          # joints.target's proximal and distal

    def plan_grasp(self, cfg, size) -> tuple[GraspPlan, float]:
        """A box squeezed across its y faces at its centre's height, on a
        pedestal PEDESTAL above the palm top."""
        o, g = cfg.object, cfg.grasp
        if o.shape != "box":
            raise ConfigError("object.shape", o.shape, "box (the gripper's planner)")
        height = o.pedestal_height or PEDESTAL
        p_WO = np.array([0.0, 0.0, PALM_TOP + height + object_half_height("box", size)])
        half = size[1] / 2
        p_WC = np.array([p_WO + [0, half, 0], p_WO - [0, half, 0]])
        n_W = np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
        touch = p_WC - TIP_RADIUS * n_W
        q_touch, q_pre = self._ik(touch, "touch"), self._ik(touch - g.pregrasp_gap * n_W,
                                                           "pre-grasp")
        ratio, friction = balanced_force_ratio(p_WC, p_WO, n_W)
        return GraspPlan(p_WO, p_WC, n_W, touch, touch - g.pregrasp_gap * n_W, q_pre, q_touch,
                         pressure_depth("box", size), "squeeze", ratio, friction), height

    def _ik(self, targets, what: str) -> np.ndarray:
        """q with each tip-sphere centre at ``targets`` (Gauss-Newton from SEED)."""
        q = np.tile(SEED, len(FINGERS))
        for _ in range(50):
            r = (targets - self.tip_centers(q)).ravel()
            if np.max(np.abs(r)) < 1e-10:
                return q
            q = q + np.linalg.lstsq(self.tip_jacobians(q).reshape(-1, q.size), r, rcond=None)[0]
        raise ConfigError("object.size", list(targets.ravel()), f"a box whose {what} pose the "
                          "gripper's fingers reach")

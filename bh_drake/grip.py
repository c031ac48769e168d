"""Small pure functions of a planned grip that every hand's planner and the
grasp setup share: how deep the tips may press, the manipulate phase's
displacement, the planned grip's friction margin and its margins while it
carries the object's weight. Units SI, W frame."""
from __future__ import annotations

import numpy as np

from .config import Config, ConfigError
from .grasp_analysis import grasp_matrix, internal_forces
from .grasp_planning import GraspPlan, penetration_at, pressure_depth
from .object_kinematics import rotation_exp
from .tip_ik import tip_ik

TWIST_NAMES = ("vx", "vy", "vz", "wx", "wy", "wz")
# Halvings of a manipulate motion part tried for the largest its grasp reaches.
MOTION_HALVINGS = 8

# N: a grip on the cone's edge (margin 0 up to rounding, e.g. the pinch at mu =
# 0.5, whose margin came out 4e-15) is not a grip that holds.
MIN_FRICTION_MARGIN = 1e-6
GRAVITY = 9.81              # m/s^2, as the plant's default


def press_depth(cfg: Config, size, force: float, tip_radius: float) -> float:
    """How deep (m) the tips must be able to go: 1.5 x the penetration at
    ``force`` (true modulus) of a tip of ``tip_radius`` (m; the hand's smallest
    goes deepest) + 2 mm. The fingertip reference is clamped to it."""
    o = cfg.object
    return 1.5 * penetration_at(o.hydroelastic_modulus, pressure_depth(o.shape, size),
                                force, tip_radius) + 0.002


def object_motion(cfg: Config):
    """The manipulate phase's final displacement: (dp (3) m, dr (3) rad), W frame."""
    m = cfg.manipulation
    axis = np.asarray(m.roll_axis, float)
    return np.array([0.0, 0.0, m.lift]), m.roll * axis / np.linalg.norm(axis)


def describe_twists(basis) -> str:
    """'[wx -1, vy -0.029]; ...': each basis twist's components above 0.01."""
    out = []
    for b in np.asarray(basis).T:
        b = b * np.sign(b[np.argmax(np.abs(b))])
        terms = [f"{TWIST_NAMES[i]} {b[i]:.3g}" for i in np.argsort(-np.abs(b))
                 if abs(b[i]) > 0.01]
        out.append("[" + ", ".join(terms) + "]")
    return "; ".join(out) or "none"


def motion_outside(cfg: Config, basis) -> list:
    """(key, value, what) of each part of the manipulate motion (the lift, the
    roll) that leaves the manipulable twists ``basis`` (6 x k, orthonormal)."""
    dp, dr = object_motion(cfg)
    missing = []
    for key, value, twist, name in (
            ("manipulation.lift", cfg.manipulation.lift, np.r_[dp, 0, 0, 0], "lift along z"),
            ("manipulation.roll", cfg.manipulation.roll, np.r_[0, 0, 0, dr],
             f"roll about {list(cfg.manipulation.roll_axis)}")):
        v = twist / max(np.linalg.norm(twist), 1e-15)
        if np.linalg.norm(v - basis @ (basis.T @ v)) > 1e-6:
            missing.append((key, value, name))
    return missing


def _reaches(hand, plan: GraspPlan, dp, dr) -> bool:
    """Whether the touch pose's tips, carried with the object moved by (dp, dr)
    about its centre, are within the hand's joints (tip IK, its limits)."""
    R = rotation_exp(dr)
    tips = plan.p_WO + dp + (plan.p_WT_touch - plan.p_WO) @ R.T
    return tip_ik(hand.tip_centers, hand.tip_jacobians, plan.q_touch, tips,
                  hand.joint_limits())[1]


def reach_error(hand, cfg: Config, plan: GraspPlan) -> ConfigError | None:
    """The ConfigError naming manipulation.lift (or .roll) when the grasp's tips,
    carried with the object through the manipulate motion's end, leave the
    hand's reach, with the largest of that part it reaches (halvings, the other
    part as asked); None when it reaches."""
    dp, dr = object_motion(cfg)
    if _reaches(hand, plan, dp, dr):
        return None
    m, bounds = cfg.manipulation, {}
    for key, asked, unit, part in (("manipulation.lift", m.lift, "m", 0),
                                   ("manipulation.roll", m.roll, "rad", 1)):
        scale = next((0.5 ** i for i in range(1, MOTION_HALVINGS + 1)
                      if _reaches(hand, plan, *((0.5 ** i * dp, dr) if part == 0
                                                else (dp, 0.5 ** i * dr)))), 0.0)
        if asked and scale:
            bounds[key] = (asked, scale * asked, unit)
    said = [f"{k} at most about {most:.3g} {unit} with the other as asked"
            for k, (_, most, unit) in sorted(bounds.items(), key=lambda b: -b[1][1] / b[1][0])]
    key = next(iter(sorted(bounds, key=lambda k: -bounds[k][1] / bounds[k][0])),
               "manipulation.lift" if m.lift else "manipulation.roll")
    return ConfigError(key, getattr(m, key.split(".")[1]),
                       f"{' or '.join(said) or 'a smaller lift and roll'}: this "
                       f"{cfg.object.shape}'s grasp leaves the {hand.name} hand's joints lifted "
                       f"{m.lift} m and rolled {m.roll} rad")


def friction_margin(cfg: Config, plan: GraspPlan) -> float:
    """mu F_i - |f_t,i| (N, min over fingers) of the planned grip at its targets."""
    targets = cfg.grasp.desired_force * plan.force_ratio
    G = grasp_matrix(plan.p_WC, plan.p_WO)
    f = internal_forces(G, plan.n_W, targets).reshape(-1, 3)
    tangential = f - np.sum(f * plan.n_W, axis=1)[:, None] * plan.n_W
    return float(np.min(cfg.object.friction * targets - np.linalg.norm(tangential, axis=1)))


def load_forces(G, mass: float) -> np.ndarray:
    """Contact forces (3n, N) that hold ``mass`` (kg) against gravity: G f =
    [m g z; 0], minimum norm."""
    wrench = np.array([0.0, 0.0, mass * GRAVITY, 0.0, 0.0, 0.0])
    return np.linalg.lstsq(G, wrench, rcond=None)[0]


def grip_per_newton(plan: GraspPlan) -> np.ndarray:
    """The planned internal contact forces (3n, N) at F_d = 1 N (targets force_ratio)."""
    G = grasp_matrix(plan.p_WC, plan.p_WO)
    return internal_forces(G, plan.n_W, plan.force_ratio)


def max_desired_force(hand, cfg: Config, plan: GraspPlan) -> float:
    """The largest grasp.desired_force (N) ``hand``'s check_grip accepts: the
    grip's actuator torques grow as F_d."""
    return float(1.0 / hand.grip_effort(cfg, plan, grip_per_newton(plan))[0])


def carried_forces(plan: GraspPlan, forces, mass: float) -> np.ndarray:
    """(len(forces), 3n) N: the grip at F_d = each of ``forces`` (N), its planned
    internal forces at their targets F_d x force_ratio, plus the minimum-norm
    contact forces that hold the weight of ``mass`` (kg, load_forces)."""
    G = grasp_matrix(plan.p_WC, plan.p_WO)
    return np.asarray(forces, float)[:, None] * grip_per_newton(plan) + load_forces(G, mass)


def carry_margins(plan: GraspPlan, forces, mu: float) -> np.ndarray:
    """mu f_n - |f_t| (N, (k, n) per finger) of contact forces ``forces`` (k x
    3n, e.g. carried_forces) along the planned normals. A negative margin is a
    finger that slips: its share of the load is outside its friction cone."""
    f = np.asarray(forces, float).reshape(-1, len(plan.n_W), 3)
    fn = np.sum(f * plan.n_W, axis=2)
    ft = np.linalg.norm(f - fn[..., None] * plan.n_W, axis=2)
    return mu * fn - ft

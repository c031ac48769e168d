"""Small pure functions of a planned grip that every hand's planner and the
grasp setup share: how deep the tips may press, the manipulate phase's
displacement, the planned grip's friction margin and its margins while it
carries the object's weight. Units SI, W frame."""
from __future__ import annotations

import numpy as np

from . import kinematics as kin
from .config import Config
from .grasp_analysis import internal_forces
from .grasp_planning import GraspPlan, penetration_at, pressure_depth

# N: a grip on the cone's edge (margin 0 up to rounding, e.g. the pinch at mu =
# 0.5, whose margin came out 4e-15) is not a grip that holds.
MIN_FRICTION_MARGIN = 1e-6
GRAVITY = 9.81              # m/s^2, as the plant's default


def press_depth(cfg: Config, size, force: float) -> float:
    """How deep (m) the tips must be able to go: 1.5 x the penetration at
    ``force`` (true modulus) + 2 mm. The fingertip reference is clamped to it."""
    o = cfg.object
    return 1.5 * penetration_at(o.hydroelastic_modulus, pressure_depth(o.shape, size),
                                force) + 0.002


def object_motion(cfg: Config):
    """The manipulate phase's final displacement: (dp (3) m, dr (3) rad), W frame."""
    m = cfg.manipulation
    axis = np.asarray(m.roll_axis, float)
    return np.array([0.0, 0.0, m.lift]), m.roll * axis / np.linalg.norm(axis)


def friction_margin(cfg: Config, plan: GraspPlan) -> float:
    """mu F_i - |f_t,i| (N, min over fingers) of the planned grip at its targets."""
    targets = cfg.grasp.desired_force * plan.force_ratio
    G = kin.grasp_matrix(plan.p_WC, plan.p_WO)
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
    G = kin.grasp_matrix(plan.p_WC, plan.p_WO)
    return internal_forces(G, plan.n_W, plan.force_ratio)


def max_desired_force(hand, cfg: Config, plan: GraspPlan) -> float:
    """The largest grasp.desired_force (N) ``hand``'s check_grip accepts: the
    grip's actuator torques grow as F_d."""
    return float(1.0 / hand.grip_effort(cfg, plan, grip_per_newton(plan))[0])


def carried_forces(plan: GraspPlan, forces, mass: float) -> np.ndarray:
    """(len(forces), 3n) N: the grip at F_d = each of ``forces`` (N), its planned
    internal forces at their targets F_d x force_ratio, plus the minimum-norm
    contact forces that hold the weight of ``mass`` (kg, load_forces)."""
    G = kin.grasp_matrix(plan.p_WC, plan.p_WO)
    return np.asarray(forces, float)[:, None] * grip_per_newton(plan) + load_forces(G, mass)


def carry_margins(plan: GraspPlan, forces, mu: float) -> np.ndarray:
    """mu f_n - |f_t| (N, (k, n) per finger) of contact forces ``forces`` (k x
    3n, e.g. carried_forces) along the planned normals. A negative margin is a
    finger that slips: its share of the load is outside its friction cone."""
    f = np.asarray(forces, float).reshape(-1, len(plan.n_W), 3)
    fn = np.sum(f * plan.n_W, axis=2)
    ft = np.linalg.norm(f - fn[..., None] * plan.n_W, axis=2)
    return mu * fn - ft

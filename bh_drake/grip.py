"""Small pure functions of a planned grip that every hand's planner and the
grasp setup share: how deep the tips may press, the manipulate phase's
displacement and the planned grip's friction margin. Units SI, W frame."""
from __future__ import annotations

import numpy as np

from . import kinematics as kin
from .config import Config
from .grasp_analysis import internal_forces
from .grasp_planning import GraspPlan, penetration_at, pressure_depth

# N: a grip on the cone's edge (margin 0 up to rounding, e.g. the pinch at mu =
# 0.5, whose margin came out 4e-15) is not a grip that holds.
MIN_FRICTION_MARGIN = 1e-6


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
    f = internal_forces(G, plan.n_W, targets).reshape(3, 3)
    tangential = f - np.sum(f * plan.n_W, axis=1)[:, None] * plan.n_W
    return float(np.min(cfg.object.friction * targets - np.linalg.norm(tangential, axis=1)))

"""The Allegro's grasp planner: a fingertip grasp of a sphere with the thumb
opposed to the three fingers, each tip pushing along the sphere's radius,
the four pushes balanced (equal magnitudes, no friction needed).

The tips' common workspace lies in front of the palm (+x) around the
knuckles' height, where the thumb reaches; the hand is mounted high enough
(AllegroHand.base_position) for a pedestal to bring the sphere there.
"""
from __future__ import annotations

import numpy as np

from ...config import Config, ConfigError
from ...grasp_planning import GraspPlan, balanced_force_ratio, pressure_depth
from ...tip_ik import tip_ik

FINGERS = ("index", "middle", "ring", "thumb")      # every tip grasps
# Seeds of the planner (rad, the grasping fingers' joints in order) and its
# Gauss-Newton steps: the first seed that converges gives the plan.
SEEDS = (np.array([0.0, 0.9, 0.9, 0.4] * 3 + [1.1, 0.4, 0.9, 0.9]),
         np.array([0.0, 1.2, 0.6, 0.6] * 3 + [1.2, 0.4, 0.8, 1.1]))
STEPS, TOL, MARGIN = 80, 1e-9, 0.02          # -, m, rad inside the limits


def _residual(hand, q, c, rho, rows):
    """|t_i - c| - rho per grasping tip, then the sum of their unit pushes."""
    d = hand.tip_centers(q)[rows] - c
    norm = np.linalg.norm(d, axis=1)
    return np.r_[norm - rho, (d / norm[:, None]).sum(axis=0)]


def _solve(hand, seed, rho, joints, rows, limits):
    """(q, c) with the grasping tips on the sphere of radius rho about c and
    their radial pushes balanced, from ``seed``; None if it does not converge."""
    q = hand.home_positions().copy()
    q[joints] = seed
    c = hand.tip_centers(q)[rows].mean(axis=0)
    lo, hi = limits[joints, 0] + MARGIN, limits[joints, 1] - MARGIN
    for _ in range(STEPS):
        r = _residual(hand, q, c, rho, rows)
        if np.max(np.abs(r)) < TOL:
            return q, c
        x0, J = np.r_[q[joints], c], np.zeros((r.size, len(joints) + 3))
        for k in range(x0.size):        # numeric: the radial residuals' Jacobian
            x = x0.copy()
            x[k] += 1e-7
            qk = q.copy()
            qk[joints] = x[:len(joints)]
            J[:, k] = (_residual(hand, qk, x[len(joints):], rho, rows) - r) / 1e-7
        x = x0 + 0.7 * np.linalg.lstsq(J, -r, rcond=None)[0]
        q[joints], c = np.clip(x[:len(joints)], lo, hi), x[len(joints):]
    return None


def plan_sphere(hand, cfg: Config, size, palm_top: float) -> tuple[GraspPlan, float]:
    """(plan, pedestal height) of cfg's sphere (radius size[0]) held by the
    four tips; the pedestal height puts the sphere's centre
    where the plan grasps it (its base at ``palm_top``, m)."""
    o, g = cfg.object, cfg.grasp
    if o.shape != "sphere":
        raise ConfigError("object.shape", o.shape, "sphere (the Allegro's planner)")
    radius, tip = size[0], hand.fingers()[0].tip_radius
    names = [f.name for f in hand.fingers()]
    rows = [names.index(f) for f in FINGERS]
    joints = [j for f in FINGERS for j in hand.finger_joints()[f]]
    limits = hand.joint_limits()
    for seed in SEEDS:
        found = _solve(hand, seed, radius + tip, joints, rows, limits)
        if found is not None:
            break
    else:
        raise ConfigError("object.size", list(size), "a sphere the Allegro's four tips "
                          "reach around")
    q_touch, c = found
    touch = hand.tip_centers(q_touch)[rows]
    n_W = (c - touch) / np.linalg.norm(c - touch, axis=1)[:, None]
    p_WC = touch + tip * n_W
    height = c[2] - radius - palm_top
    if height <= 0:
        raise ConfigError("object.size", list(size), "a sphere held above the pedestal's base")
    pre = touch - g.pregrasp_gap * n_W
    q_pre, opened = tip_ik(hand.tip_centers, hand.tip_jacobians, q_touch, pre, limits, rows,
                           joints, STEPS, TOL)
    if not opened:
        # The approach would come from a pose short of the pre-grasp, its tips
        # not clear of the sphere (a 60 mm sphere was knocked off its pedestal).
        raise ConfigError("object.size", list(size),
                          f"a sphere the Allegro's four tips reach around and open from by "
                          f"grasp.pregrasp_gap={g.pregrasp_gap} m within their joints' limits")
    ratio, friction = balanced_force_ratio(p_WC, c, n_W)
    return GraspPlan(c, p_WC, n_W, touch, pre, q_pre, q_touch, pressure_depth("sphere", size),
                     "fingertip", ratio, friction), float(height)

"""The Allegro's grasp planner: a fingertip grasp of a sphere, of an upright
cylinder or of an upright box, by the four tips with the thumb opposed to the
fingers, each tip pushing along the object's radius (a cylinder's:
horizontal) or into a side face (a box's, box_grasp.py), the four pushes
balanced (equal magnitudes, no friction needed; on a cylinder also their
moments, which its axis does not take).

The tips' common workspace lies in front of the palm (+x) around the
knuckles' height, where the thumb reaches; the hand is mounted high enough
(AllegroHand.base_position) for a pedestal to bring the sphere there.
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from ...config import Config, ConfigError
from ...grasp_planning import (GraspPlan, balanced_force_ratio, object_half_height,
                               pressure_depth)
from ...tip_ik import tip_ik
from .box_grasp import BOX_FACES, BoxScene

FINGERS = ("index", "middle", "ring", "thumb")      # every tip grasps
# Seeds of the planner (rad, the grasping fingers' joints in order) and its
# Gauss-Newton steps: the first seed that converges gives the plan.
SEEDS = (np.array([0.0, 0.9, 0.9, 0.4] * 3 + [1.1, 0.4, 0.9, 0.9]),
         np.array([0.0, 1.2, 0.6, 0.6] * 3 + [1.2, 0.4, 0.8, 1.1]))
STEPS, TOL, MARGIN = 80, 1e-9, 0.02          # -, m, rad inside the limits
MIN_PEDESTAL = 0.005       # m, the least pedestal an upright cylinder or box is planned on
# m: a box's approach passes through a pose with each tip this far off its
# face (straight from home the thumb's tip crossed the box's near face).
BOX_APPROACH_GAP = 0.015
APPROACH_SAMPLES = 20      # poses checked on each segment of a box's approach
# m: the object an empty object.size means, one its four tips reach around and
# its 0.7 N m motors carry: the preset's sphere; the cylinder its seeds were
# converged on (CYLINDER_SEEDS); a box the fingers reach around with the joint
# margin (a 35 mm square one is refused, docs/hands.md).
OBJECT_SIZES = {"sphere": [0.025], "cylinder": [0.02, 0.06], "box": [0.03, 0.03, 0.05]}


def _residual(hand, q, c, rho, rows):
    """|t_i - c| - rho per grasping tip, then the sum of their unit pushes."""
    d = hand.tip_centers(q)[rows] - c
    norm = np.linalg.norm(d, axis=1)
    return np.r_[norm - rho, (d / norm[:, None]).sum(axis=0)]


def _cylinder_residual(hand, q, c, rho, rows):
    """Per grasping tip its horizontal distance from the axis through c less
    rho, then the sum of their unit horizontal pushes and of their moments
    about c's height (x, y; equal pushes: independent of c's height)."""
    t = hand.tip_centers(q)[rows]
    d = (t - c)[:, :2]
    norm = np.linalg.norm(d, axis=1)
    n = -d / norm[:, None]
    z = t[:, 2] - t[:, 2].mean()
    return np.r_[norm - rho, n.sum(axis=0), (z[:, None] * n).sum(axis=0)]


def _solve(hand, seed, residual, joints, limits):
    """(q, c) with ``residual(q, c)`` zero (the tips on the object of centre c,
    their pushes balanced), from ``seed``; None if it does not converge."""
    q = hand.home_positions().copy()
    q[joints] = seed
    rows = _rows(hand)
    c = hand.tip_centers(q)[rows].mean(axis=0)
    lo, hi = limits[joints, 0] + MARGIN, limits[joints, 1] - MARGIN
    for _ in range(STEPS):
        r = residual(q, c)
        if np.max(np.abs(r)) < TOL:
            return q, c
        x0, J = np.r_[q[joints], c], np.zeros((r.size, len(joints) + 3))
        for k in range(x0.size):        # numeric: the radial residuals' Jacobian
            x = x0.copy()
            x[k] += 1e-7
            qk = q.copy()
            qk[joints] = x[:len(joints)]
            J[:, k] = (residual(qk, x[len(joints):]) - r) / 1e-7
        x = x0 + 0.7 * np.linalg.lstsq(J, -r, rcond=None)[0]
        q[joints], c = np.clip(x[:len(joints)], lo, hi), x[len(joints):]
    return None


def _joints(hand) -> list[int]:
    return [j for f in FINGERS for j in hand.finger_joints()[f]]


def _rows(hand) -> list[int]:
    names = [f.name for f in hand.fingers()]
    return [names.index(f) for f in FINGERS]


def _sphere_touch(hand, size, joints, limits, palm_top):
    """The (q, centre, inward normals) of the four tips on the sphere from the
    first seed that converges (only that one: the second seed's grasp of a
    60 mm sphere, which the first cannot open from, dropped it)."""
    rows, rho = _rows(hand), size[0] + hand.fingers()[0].tip_radius
    for seed in SEEDS:
        found = _solve(hand, seed, lambda q, c: _residual(hand, q, c, rho, rows), joints,
                       limits)
        if found is not None:
            q, c = found
            touch = hand.tip_centers(q)[rows]
            yield q, c, (c - touch) / np.linalg.norm(c - touch, axis=1)[:, None]
            return


def _cylinder_touch(hand, size, joints, limits, palm_top):
    """Each (q, centre, inward normals) of the four tips on the upright
    cylinder's side, one a seed: each tip's sphere clear of its ends by one tip
    radius, its centre (the COM) between the tips' heights (a cylinder held
    below its COM topples once the support goes: 25 mm x 100 mm did), the
    cylinder as low as that allows above MIN_PEDESTAL."""
    rows, tip = _rows(hand), hand.fingers()[0].tip_radius
    radius, reach = size[0], size[1] / 2 - tip
    for seed in CYLINDER_SEEDS:
        found = _solve(hand, seed, lambda q, c: _cylinder_residual(
            hand, q, c, radius + tip, rows), joints, limits)
        if found is None:
            continue
        q, c = found
        touch = hand.tip_centers(q)[rows]
        lo = max(touch[:, 2].max() - reach, touch[:, 2].min())
        hi = min(touch[:, 2].min() + reach, touch[:, 2].max())
        if lo > hi:
            continue
        c = np.r_[c[:2], np.clip(palm_top + size[1] / 2 + MIN_PEDESTAL, lo, hi)]
        d = np.c_[(c - touch)[:, :2], np.zeros(len(rows))]
        yield q, c, d / np.linalg.norm(d, axis=1)[:, None]


def _box_touch(hand, size, joints, limits, palm_top):
    """Each (q, centre, inward normals) of the four tips on the upright box's
    side faces (box_grasp.BOX_FACES) that the IK of the hand and the box
    together (box_grasp.BoxScene) finds from a seed, the cylinder's first."""
    rows, scene = _rows(hand), _scene(hand, tuple(size))
    inward = -np.array([BOX_FACES[f] for f in FINGERS], dtype=float)
    for seed in CYLINDER_SEEDS + SEEDS:
        q0 = hand.home_positions().copy()
        q0[joints] = seed
        found = scene.touch(q0, rows, FINGERS, palm_top + size[2] / 2 + MIN_PEDESTAL)
        if found is not None:
            yield found[0], found[1], inward


@functools.lru_cache(maxsize=4)
def _scene(hand, size: tuple) -> BoxScene:
    return BoxScene(hand, size)


def _box_approach(hand, cfg: Config, size, plan: GraspPlan) -> GraspPlan:
    """``plan`` whose approach passes each tip BOX_APPROACH_GAP off its face
    first; ConfigError naming object.size if a link or a tip crosses the box
    on the way (APPROACH_SAMPLES poses a segment, joint space)."""
    rows, scene = _rows(hand), _scene(hand, tuple(size))
    far = plan.p_WT_touch - BOX_APPROACH_GAP * plan.n_W
    # A waypoint need not converge to the IK's tolerance: the clearance check
    # below is what keeps the approach off the box.
    q_far, _ = tip_ik(hand.tip_centers, hand.tip_jacobians, plan.q_pregrasp, far,
                      hand.joint_limits(), rows, _joints(hand), STEPS, TOL)
    plan = dataclasses.replace(plan, approach_via=np.array([q_far]))
    poses = plan.approach(hand.home_positions())
    for a, b in zip(poses[:-1], poses[1:]):
        for s in np.linspace(0.0, 1.0, APPROACH_SAMPLES + 1):
            q = (1 - s) * a + s * b
            if min(scene.link_clearance(q, plan.p_WO), scene.tip_clearance(q, plan.p_WO)) < 0:
                raise ConfigError("object.size", list(size), "a box the Allegro's fingers "
                                  "reach without crossing it on their approach")
    return plan


TOUCH = {"sphere": _sphere_touch, "cylinder": _cylinder_touch, "box": _box_touch}
# A shape's approach beyond the straight one in joint space (the plan's own).
APPROACH = {"box": _box_approach}
# The cylinder's seeds (rad, as SEEDS): converged grasps of a 20 mm x 60 mm
# cylinder whose pushes span the plane most evenly (the smallest singular
# value of their horizontal directions): in each the thumb is opposed to one
# finger and the other two to each other.
CYLINDER_SEEDS = (
    np.array([-0.084, 1.282, 1.331, 0.406, -0.381, 1.33, 1.261, 0.328, 0.302, 1.08, 0.737,
              0.427, 1.358, 0.155, 1.304, 0.495]),
    np.array([-0.302, 1.402, 1.297, 0.652, -0.391, 1.08, 1.05, 0.743, -0.032, 1.363, 1.447,
              0.72, 1.193, 0.347, 1.136, 1.332]),
    np.array([-0.225, 1.407, 1.072, 0.798, -0.416, 1.525, 0.871, 0.204, 0.45, 1.317, 1.343,
              1.13, 1.304, 0.759, 0.514, 0.681]))


def plan_tips(hand, cfg: Config, size, palm_top: float) -> tuple[GraspPlan, float]:
    """(plan, pedestal height) of cfg's sphere (radius size[0]), upright
    cylinder (radius, length) or upright box (edges x, y, z) held by the four
    tips; the pedestal height puts
    the object's centre where the plan grasps it (its base at ``palm_top``, m).
    The first touch that opens to the pre-grasp and whose grip the hand's
    actuators carry (Hand.check_grip) is the plan; else the first refusal."""
    o = cfg.object
    if o.shape not in TOUCH:
        raise ConfigError("object.shape", o.shape, f"{' or '.join(TOUCH)} (the Allegro's "
                          "planner's shapes)")
    joints = _joints(hand)
    refusal = None
    for touch in TOUCH[o.shape](hand, size, joints, hand.joint_limits(), palm_top):
        try:
            plan, height = _plan(hand, cfg, size, palm_top, touch, joints)
            if o.shape in APPROACH:
                plan = APPROACH[o.shape](hand, cfg, size, plan)
            hand.check_grip(cfg, plan, cfg.grasp.desired_force * plan.force_ratio)
            return plan, height
        except ConfigError as e:
            refusal = refusal or e
    raise refusal or ConfigError("object.size", list(size),
                                 f"a {o.shape} the Allegro's four tips reach around")


def _plan(hand, cfg: Config, size, palm_top: float, touch, joints) -> tuple[GraspPlan, float]:
    """The plan of one touch (q, centre, inward normals): the pre-grasp pose
    grasp.pregrasp_gap back along each normal, the force ratio."""
    o, g = cfg.object, cfg.grasp
    rows, tip, limits = _rows(hand), hand.fingers()[0].tip_radius, hand.joint_limits()
    q_touch, c, n_W = touch
    tips = hand.tip_centers(q_touch)[rows]
    p_WC = tips + tip * n_W
    height = c[2] - object_half_height(o.shape, size) - palm_top
    if height <= 0:
        raise ConfigError("object.size", list(size),
                          f"a {o.shape} held above the pedestal's base")
    pre = tips - g.pregrasp_gap * n_W
    q_pre, opened = tip_ik(hand.tip_centers, hand.tip_jacobians, q_touch, pre, limits, rows,
                           joints, STEPS, TOL)
    if not opened:
        # The approach would come from a pose short of the pre-grasp, its tips
        # not clear of the sphere (a 60 mm sphere was knocked off its pedestal).
        raise ConfigError("object.size", list(size),
                          f"a {o.shape} the Allegro's four tips reach around and open from "
                          f"by grasp.pregrasp_gap={g.pregrasp_gap} m within their joints' "
                          "limits")
    ratio, friction = balanced_force_ratio(p_WC, c, n_W)
    return GraspPlan(c, p_WC, n_W, tips, pre, q_pre, q_touch, pressure_depth(o.shape, size),
                     "fingertip", ratio, friction), float(height)

"""Grasping with the BH8-280's coupled fingers: its kinematics on its own
MultibodyPlant, the grasp planner for 1-DOF fingers, and the grasp's
manipulable subspace through 4 motors.

The analytic kinematics (bh_drake.hands.paper.kinematics) has the paper's lengths as module
constants, used by the paper hand's planner and systems; the BH8-280's
fingertip positions and Jacobians are evaluated here on a MultibodyPlant of
bh8_280.sdf (CalcPointsPositions, CalcJacobianTranslationalVelocity), which the
generator wrote from geometry.BH8_280.

A coupled finger closes along a curve: the tip-sphere centre of q(theta) =
(proximal theta, distal theta / 3) in the finger's vertical plane. The planner
puts the object where every finger's curve meets its surface at one height
(its horizontal push directions then balance without friction); the object's
height, and so the pedestal's, follows.
"""
from __future__ import annotations

import numpy as np

from ...config import Config, ConfigError
from ...grasp_analysis import coupled_manipulable_subspace, grasp_matrix, internal_forces
from ...grasp_planning import GraspPlan, balanced_force_ratio, object_half_height, \
    pressure_depth
from ...grip import describe_twists, motion_outside
from ...hand_interface.base import EFFORT_SHARE
from ..paper import kinematics as kin
from . import transmission as bh8

GRID_POINTS = 2441         # flexion angles from 0 to the proximal limit, ~1 mrad apart
MIN_PEDESTAL = 0.01        # m: a shorter post would put the object on the palm
EDGE_MARGIN = 0.005        # m, tip-sphere centres inside a box face's edges (the patch radius)


def finger_angles(w, engaged=(True, True, True), latched=(0.0, 0.0, 0.0)) -> np.ndarray:
    """q (8, rad) of motor angles w (4): spread w_0 on both spread joints, each
    distal at w_k / 3, each proximal at w_k or, its clutch broken, at the
    ``latched`` proximal angle."""
    q = bh8.joint_positions(w)
    for k, (p, _) in enumerate(bh8.FLEX_JOINTS):
        if not engaged[k]:
            q[p] = latched[k]
    return q


def spread_for(g: kin.HandGeometry, shape: str) -> float:
    """The spread (rad): 0 for a box (F1, F2 side by side, pushing -y); for a
    sphere or cylinder the one whose finger planes all pass through the object's
    axis at equal distances from the proximal joints, cot(s / 2) = 2 y_f / x_f."""
    return 0.0 if shape == "box" else 2.0 * np.arctan(g.finger_x / (2.0 * g.finger_y))


def _layout(g: kin.HandGeometry, shape: str, size, spread: float):
    """(y of the object's axis (m), push directions n_W (3 x 3), distance from the
    axis to each finger's surface along its push (3,), m)."""
    if shape == "box":
        y_o = 0.0
        n_W = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
        return y_o, n_W, np.full(3, size[1] / 2)
    y_o = g.finger_y - g.finger_x / np.tan(spread)
    s, c = np.sin(spread), np.cos(spread)
    n_W = np.array([[s, -c, 0.0], [-s, -c, 0.0], [0.0, 1.0, 0.0]])   # -u(spread)
    return y_o, n_W, np.full(3, size[0])


def _proximal_joints(g: kin.HandGeometry, spread: float) -> np.ndarray:
    u = np.array([[-np.sin(spread), np.cos(spread)], [np.sin(spread), np.cos(spread)],
                  [0.0, -1.0]])
    bases = np.array([[-g.finger_x, g.finger_y], [g.finger_x, g.finger_y], [0.0, -g.finger_y]])
    return np.column_stack([bases + g.l_knuckle * u, np.full(3, g.h_base)])


def _closing_thetas(hand, spread: float, n_W, targets) -> np.ndarray:
    """Per finger the first flexion angle (rad) at which its tip-sphere centre has
    advanced ``targets`` (3, m) along n_W from its proximal joint; nan if never."""
    joints = _proximal_joints(hand.geometry, spread)
    grid = np.linspace(0.0, hand.geometry.lim_prox[1], GRID_POINTS)
    along = np.array([[np.dot(p - joints[i], n_W[i]) for i, p in
                       enumerate(hand.tip_centers(bh8.joint_positions([spread, t, t, t])))]
                      for t in grid])                                 # (grid, 3)
    out = np.full(3, np.nan)
    for i in range(3):
        k = np.nonzero(along[:, i] >= targets[i])[0]
        if k.size and k[0] > 0:
            a, b = along[k[0] - 1, i], along[k[0], i]
            out[i] = np.interp(targets[i], [a, b], grid[k[0] - 1:k[0] + 1])
    return out


def plan_coupled_grasp(hand, cfg: Config, size) -> tuple[GraspPlan, float]:
    """(plan, pedestal height) of a coupled hand's grasp of cfg's object of
    dimensions ``size``: box two-against-one at spread 0, sphere and cylinder
    radial at spread_for(); ConfigError (object.size) if the coupled fingers
    cannot close on it."""
    o, g, geo = cfg.object, cfg.grasp, hand.geometry
    geometry = "two_against_one" if o.shape == "box" else "radial"
    spread = spread_for(geo, o.shape)
    y_o, n_W, reach = _layout(geo, o.shape, size, spread)
    joints = _proximal_joints(geo, spread)
    axis = np.array([0.0, y_o, 0.0])
    # How far each tip-sphere centre must advance along its push from its
    # proximal joint to touch: to the object's axis, less its surface and the tip.
    depth = np.array([np.dot(axis - joints[i], n_W[i]) for i in range(3)]) \
        - reach - geo.tip_radius
    theta = _closing_thetas(hand, spread, n_W, depth)
    theta_pre = _closing_thetas(hand, spread, n_W, depth - g.pregrasp_gap)
    if not np.all(np.isfinite(theta) & np.isfinite(theta_pre)):
        raise ConfigError("object.size", list(size), "an object the BH8-280's coupled "
                          "fingers close on (a finger's curve misses this one)")
    q_touch = bh8.joint_positions([spread, *theta])
    q_pre = bh8.joint_positions([spread, *theta_pre])
    p_touch = hand.tip_centers(q_touch)
    z_o = float(np.mean(p_touch[:, 2]))
    height = z_o - object_half_height(o.shape, size) - geo.h_base
    _check_placement(o.shape, size, p_touch, z_o, height)
    p_WO = np.array([0.0, y_o, z_o])
    p_WC = p_touch + geo.tip_radius * n_W
    ratio, friction = balanced_force_ratio(p_WC, p_WO, n_W)
    plan = GraspPlan(p_WO, p_WC, n_W, p_touch, hand.tip_centers(q_pre), q_pre, q_touch,
                     pressure_depth(o.shape, size), geometry, ratio, friction)
    return plan, height


def _check_placement(shape, size, p_touch, z_o, height) -> None:
    """The contacts at one height (their pushes balance), on the object's faces
    (a box's: within its x extent), and a pedestal of at least MIN_PEDESTAL."""
    why = ""
    if np.ptp(p_touch[:, 2]) > 1e-3:
        why = f"the fingers touch at heights {np.round(p_touch[:, 2], 4).tolist()} m"
    elif shape == "box" and np.max(np.abs(p_touch[:, 0])) > size[0] / 2 - EDGE_MARGIN:
        why = "the F1/F2 tips miss the box's +y face (it is too short along x)"
    elif height < MIN_PEDESTAL:
        why = f"a pedestal of {height:.3f} m (the object would sit on the palm)"
    if why:
        raise ConfigError("object.size", list(size), f"an object the BH8-280 can grasp: {why}")


def coupled_jacobian(hand, q, engaged=(True, True, True)) -> np.ndarray:
    """J T (9 x 4, m/rad): the tip-sphere centres' velocities of the motor rates."""
    J = hand.tip_jacobians(q).reshape(9, 8)
    return J @ bh8.motor_map(engaged)


def motor_torque(hand, plan: GraspPlan, forces) -> float:
    """The largest |(J T)^T f| (N m) of the grip at normal forces ``forces`` (3, N)."""
    f = internal_forces(grasp_matrix(plan.p_WC, plan.p_WO), plan.n_W, forces)
    return float(np.max(np.abs(coupled_jacobian(hand, plan.q_touch).T @ f)))


def grip_effort(hand, cfg: Config, plan: GraspPlan, forces) -> np.ndarray:
    """(k,) per row of contact forces (k x 9, N): the larger of the motors'
    |(J T)^T f| against EFFORT_SHARE of their effort limit (check_effort) and
    the flexion motors' closing torque against CLUTCH_SHARE of the breakaway
    torque (check_clutch)."""
    torques = np.atleast_2d(np.asarray(forces, float)) @ coupled_jacobian(hand, plan.q_touch)
    effort = np.max(np.abs(torques), axis=1) / (EFFORT_SHARE * hand.geometry.effort_limit)
    clutch = np.max(torques[:, 1:], axis=1) / (
        CLUTCH_SHARE * hand.driver_config(cfg).breakaway_torque)
    return np.maximum(effort, clutch)


def check_effort(hand, cfg: Config, plan: GraspPlan, forces) -> None:
    """The motor torques (J T)^T f of the grip at the touch pose within
    EFFORT_SHARE of the effort limit the motors give (ConfigError naming the
    largest F_d that fits)."""
    worst = motor_torque(hand, plan, forces)
    limit = hand.geometry.effort_limit
    allowed = EFFORT_SHARE * limit
    if worst > allowed:
        raise ConfigError("grasp.desired_force", cfg.grasp.desired_force,
                          f"at most {cfg.grasp.desired_force * allowed / worst:.1f} N for the "
                          f"BH8-280's grasp (its motor torques reach {worst:.2f} N m; the "
                          f"motors give {limit} N m, {EFFORT_SHARE:.0%} of it for the grip)")


# Of the clutch's breakaway torque, the share the grip's feed-forward may take; the
# rest is the controllers' while the force rises. Measured: at 0.8 of the limit the
# sphere's F3 clutch broke away in the rise; at 0.6 no clutch did (box, sphere).
CLUTCH_SHARE = 0.6


def clutch_force_limit(hand, cfg: Config, plan: GraspPlan) -> float:
    """The largest grasp.desired_force (N) whose grip keeps every flexion motor's
    torque (J T)^T f at the touch pose below hand.breakaway_torque: above it the
    stalled fingers' clutches break away (the proximals stop, the distals curl)."""
    f = internal_forces(grasp_matrix(plan.p_WC, plan.p_WO), plan.n_W, plan.force_ratio)
    per_newton = float(np.max(coupled_jacobian(hand, plan.q_touch).T[1:] @ f))
    return hand.driver_config(cfg).breakaway_torque / per_newton


def manipulable(hand, plan: GraspPlan):
    """(basis (6 x k), blocked (6 x (6-k))) of the object twists [v; w] the 4
    motors can produce at the planned grasp (hard-finger contacts)."""
    G = grasp_matrix(plan.p_WC, plan.p_WO)
    return coupled_manipulable_subspace(G, coupled_jacobian(hand, plan.q_touch))


def max_clutch_force(hand, cfg: Config, plan: GraspPlan) -> float:
    """The largest grasp.desired_force (N) allowed on the BH8-280: CLUTCH_SHARE x
    clutch_force_limit."""
    return CLUTCH_SHARE * clutch_force_limit(hand, cfg, plan)


def check_clutch(hand, cfg: Config, plan: GraspPlan) -> None:
    """ConfigError (grasp.desired_force) if the grip would break the clutches away."""
    f_max = max_clutch_force(hand, cfg, plan)
    if cfg.grasp.desired_force > f_max:
        raise ConfigError(
            "grasp.desired_force", cfg.grasp.desired_force,
            f"at most {f_max:.2f} N for this {cfg.object.shape} on the BH8-280: its grip's "
            f"flexion torques must stay within {CLUTCH_SHARE:.0%} of "
            f"hand.driver.breakaway_torque={hand.driver_config(cfg).breakaway_torque} N m, "
            "or the stalled "
            "fingers' clutches break away")


def check_motion(cfg: Config, setup) -> None:
    """The manipulate experiment on the BH8-280: ConfigError naming the desired
    motion's parts (manipulation.lift, .roll) outside the manipulable subspace of
    its 4 motors; with none outside, the object-space controllers it does not
    have (manipulation.controllers)."""
    basis = setup.manipulable
    where = (f"its 4 motors leave this {setup.plan.geometry} grasp a "
             f"{basis.shape[1]}-D manipulable subspace {describe_twists(basis)} "
             "(m/s, rad/s at the object's centre)")
    missing = motion_outside(cfg, basis)
    if missing:
        key, value, _ = missing[0]
        names = " and ".join(m[2] for m in missing)
        raise ConfigError(key, value, f"0 on the BH8-280: {where}; {names} "
                          f"{'are' if len(missing) > 1 else 'is'} not reachable in it")
    raise ConfigError("manipulation.controllers", cfg.manipulation.controllers,
                      f"none on the BH8-280 yet: {where}, and no object-space "
                      "controller is built for its motors")

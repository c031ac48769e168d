"""Closed-form Barrett Hand kinematics and grasp maps (pure numpy, no pydrake).

Frames and conventions
----------------------
* W: the world frame, equal to the palm frame (the palm is welded with X_WP = I).
  z is the palm normal (up); the palm top is at z = H_BASE. Positions in m,
  angles in rad, forces in N, torques in N m.
* q is always the full 8-vector in plant position order (JOINT_NAMES). Every
  joint is revolute, so the generalized velocities are v = qdot and the
  Jacobians here are both d p / d q and the map v -> translational velocity.
* Finger i lies in a vertical plane through its base (x_i, y_i, H_BASE) that
  contains the horizontal unit vector u_i(phi), phi the spread angle:
      F1: u = (-sin phi, cos phi, 0)   (spread axis +z)
      F2: u = (+sin phi, cos phi, 0)   (spread axis -z)
      F3: u = (0, -1, 0)               (no spread joint; knuckle yawed by pi)
  In that plane the paper's eq. 14-15 (paper's y = our z, paper's x/z = our
  palm plane) give, for a point at distance `offset` along the distal link,
      r      = l2 cos(q2 + qi1) + offset cos(q2 + q3 + qi1 + qi2)   (radial)
      height = l2 sin(q2 + qi1) + offset sin(q2 + q3 + qi1 + qi2)
  measured from the proximal joint, which sits l1 out along u on the palm
  top. Hence
      p_WF = base + (l1 + r) u(phi) + (H_BASE + height) z_hat.
  offset = L_DIST is the fingertip (the end of the distal link),
  offset = L_DIST - TIP_RADIUS the centre of the fingertip collision sphere.

The geometry constants below are the one source of the hand's geometry:
models/generate_barrett_sdf.py imports them to write models/barrett.sdf, and
tests check the parsed plant against this module.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class HandGeometry:
    """One hand's lengths (m), fixed offsets and joint limits (rad), and its
    actuators' effort limit (N m): what models/generate_barrett_sdf.py writes
    into an SDF. The analytic functions of this module use the paper's
    (``PAPER``, the module constants below); another hand (bh_drake.hands)
    may evaluate its kinematics on its MultibodyPlant instead, so its value
    is the one source of its numbers too."""
    name: str
    l_knuckle: float
    l_prox: float
    l_dist: float
    tip_radius: float
    link_radius: float
    q_off_prox: float
    q_off_dist: float
    finger_x: float
    finger_y: float
    h_base: float
    lim_spread: tuple
    lim_prox: tuple
    lim_dist: tuple
    effort_limit: float

    @property
    def l_tip_center(self) -> float:
        return self.l_dist - self.tip_radius


# --- Geometry of the paper's hand (eq. 14-15, Section III). ---
H_BASE = 0.05                     # palm top height (palm frame z), m
L_KNUCKLE = 0.05                  # l1, m
L_PROX = 0.07                     # l2, m
L_DIST = 0.07                     # l3, m
TIP_RADIUS = 0.01                 # fingertip collision sphere radius, m
LINK_RADIUS = 0.009               # collision capsule along each phalanx, m
L_TIP_CENTER = L_DIST - TIP_RADIUS  # offset of the tip-sphere centre, m
Q_OFF_PROX = np.deg2rad(2.46)     # q_i1, fixed proximal pitch offset, rad
Q_OFF_DIST = np.deg2rad(40.0)     # q_i2, fixed distal offset, rad
FINGER_X = 0.025                  # m
FINGER_Y = 0.025                  # m
# (x, y) of each finger's base (spread axis / knuckle origin) on the palm top.
FINGER_BASES = {
    "f1": np.array([-FINGER_X, FINGER_Y]),
    "f2": np.array([FINGER_X, FINGER_Y]),
    "f3": np.array([0.0, -FINGER_Y]),
}
# Joint limits (rad); the distal one is relative to the proximal link.
LIM_SPREAD = (0.0, np.pi)
LIM_PROX = (0.0, 2.44)
LIM_DIST = (0.0, 0.84)
# Effort limit of every joint's actuator (N m): > 10 N x 0.19 m, the longest lever.
EFFORT_LIMIT = 3.0

PAPER = HandGeometry("paper", L_KNUCKLE, L_PROX, L_DIST, TIP_RADIUS, LINK_RADIUS, Q_OFF_PROX,
                     Q_OFF_DIST, FINGER_X, FINGER_Y, H_BASE, LIM_SPREAD, LIM_PROX, LIM_DIST,
                     EFFORT_LIMIT)

FINGERS = ("f1", "f2", "f3")
JOINT_NAMES = (
    "f1_spread", "f1_proximal", "f1_distal",
    "f2_spread", "f2_proximal", "f2_distal",
    "f3_proximal", "f3_distal",
)
NUM_JOINTS = len(JOINT_NAMES)
# finger -> indices into the 8-vector q: (spread, proximal, distal) or
# (proximal, distal) for F3.
FINGER_JOINTS = {
    "f1": (0, 1, 2),
    "f2": (3, 4, 5),
    "f3": (6, 7),
}
JOINT_LOWER = np.array([LIM_SPREAD[0], LIM_PROX[0], LIM_DIST[0]] * 2
                       + [LIM_PROX[0], LIM_DIST[0]])
JOINT_UPPER = np.array([LIM_SPREAD[1], LIM_PROX[1], LIM_DIST[1]] * 2
                       + [LIM_PROX[1], LIM_DIST[1]])

# Sign of the spread rotation about +z for F1/F2 (F2's axis is -z).
_SPREAD_SIGN = {"f1": 1.0, "f2": -1.0}
# (s, c) per finger: its plane's outward direction is u = (-s sin phi, c cos phi, 0);
# F3 has no spread (phi = 0) and its plane faces -y.
_PLANE = ((_SPREAD_SIGN["f1"], 1.0), (_SPREAD_SIGN["f2"], 1.0), (0.0, -1.0))
_Z = np.array([0.0, 0.0, 1.0])


def _check_finger(finger: str) -> None:
    if finger not in FINGERS:
        raise ValueError(f"unknown finger {finger!r}; expected one of {FINGERS}")


def _check_q(q) -> np.ndarray:
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.shape != (NUM_JOINTS,):
        raise ValueError(f"q must have {NUM_JOINTS} entries "
                         f"({', '.join(JOINT_NAMES)}), got shape {q.shape}")
    return q


def _finger_angles(q: np.ndarray, finger: str):
    """(phi, q2, q3) of one finger; phi = 0 for F3 (it has no spread joint)."""
    idx = FINGER_JOINTS[finger]
    if finger == "f3":
        return 0.0, q[idx[0]], q[idx[1]]
    return q[idx[0]], q[idx[1]], q[idx[2]]


def _u(finger: str, phi: float) -> np.ndarray:
    """Horizontal unit direction of the finger plane (outward), palm frame."""
    s, c = _PLANE[FINGERS.index(finger)]
    return np.array([-s * np.sin(phi), c * np.cos(phi), 0.0])


def fingertip_position(q, finger: str, offset: float = L_DIST) -> np.ndarray:
    """p_WF: position (m, palm = world frame) of the point F at distance
    `offset` (m) along finger `finger`'s distal link axis (eq. 14-15 plus the
    finger base and knuckle). q: full 8-vector of joint angles (rad).

    offset = L_DIST gives the fingertip, L_TIP_CENTER the tip-sphere centre.
    """
    _check_finger(finger)
    return tip_kinematics(q, offset)[0][FINGERS.index(finger)]


def distal_axis_points(q, finger: str, offsets) -> np.ndarray:
    """(len(offsets), 3): points at several ``offsets`` (m) along the distal
    link's axis, one FK evaluation (the contact sensor needs three per finger)."""
    q = _check_q(q)
    phi, q2, q3 = _finger_angles(q, finger)
    u = _u(finger, phi)
    base = np.array([*FINGER_BASES[finger], H_BASE]) + L_KNUCKLE * u
    t1 = q2 + Q_OFF_PROX
    t2 = t1 + q3 + Q_OFF_DIST
    p_joint = base + L_PROX * (np.cos(t1) * u + np.sin(t1) * _Z)
    axis = np.cos(t2) * u + np.sin(t2) * _Z
    return p_joint + np.outer(np.asarray(offsets, float), axis)


def proximal_joint_position(q, finger: str) -> np.ndarray:
    """p_W of finger's proximal joint axis point (m): the knuckle's end."""
    phi = _finger_angles(_check_q(q), finger)[0]
    return np.array([*FINGER_BASES[finger], H_BASE]) + L_KNUCKLE * _u(finger, phi)


def fingertip_positions(q, offset: float = L_DIST) -> np.ndarray:
    """(3, 3) array, row i = p_WF of finger FINGERS[i] (m, world frame)."""
    return np.array([fingertip_position(q, f, offset) for f in FINGERS])


def fingertip_jacobian(q, finger: str, offset: float = L_DIST) -> np.ndarray:
    """J_WF: (3, 8) analytic translational Jacobian d p_WF / d q (m/rad) of the
    point of fingertip_position(q, finger, offset), expressed in the world
    (palm) frame. Columns of the other fingers' joints are zero. Since all
    joints are revolute, v_WF = J_WF qdot."""
    _check_finger(finger)
    return tip_kinematics(q, offset)[1][FINGERS.index(finger)]


_SPREAD_COLS = (FINGER_JOINTS["f1"][0], FINGER_JOINTS["f2"][0], None)
_FLEX_COLS = tuple(FINGER_JOINTS[f][-2:] for f in FINGERS)


def tip_kinematics(q, offset: float = L_DIST):
    """(p (3, 3), J (3, 3, 8)): eq. 14-15's position p_WF (m, W) of the point
    at ``offset`` (m) along each distal link's axis and its translational
    Jacobian d p_WF / d q (m/rad, W), every finger at once (row i:
    FINGERS[i]). Compiled (the controllers need them every step, and
    numpy's per-call cost dominates on arrays this small)."""
    return _tip_kinematics(_check_q(q), float(offset))


# The tip kinematics' per-finger constants as arrays the compiled code reads:
# (s, c) of _PLANE, the base (x, y), the spread column (-1: none), the flexion
# columns.
_PLANE_A = np.array(_PLANE)
_BASES_A = np.array([FINGER_BASES[f] for f in FINGERS])
_SPREAD_A = np.array([-1 if c is None else c for c in _SPREAD_COLS])
_FLEX_A = np.array(_FLEX_COLS)


@njit(cache=True)
def _tip_kinematics(q, offset):
    p = np.empty((3, 3))
    J = np.zeros((3, 3, NUM_JOINTS))
    for i in range(3):
        s, c = _PLANE_A[i, 0], _PLANE_A[i, 1]
        spread, j2, j3 = _SPREAD_A[i], _FLEX_A[i, 0], _FLEX_A[i, 1]
        phi = 0.0 if spread < 0 else q[spread]
        t1 = q[j2] + Q_OFF_PROX
        t2 = t1 + q[j3] + Q_OFF_DIST
        c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
        sp, cp = math.sin(phi), math.cos(phi)
        ux, uy = -s * sp, c * cp            # u = (-s sin phi, c cos phi, 0)
        reach = L_KNUCKLE + L_PROX * c1 + offset * c2
        p[i, 0] = _BASES_A[i, 0] + reach * ux
        p[i, 1] = _BASES_A[i, 1] + reach * uy
        p[i, 2] = H_BASE + L_PROX * s1 + offset * s2
        dr2, dr3 = -L_PROX * s1 - offset * s2, -offset * s2
        J[i, 0, j2], J[i, 1, j2], J[i, 2, j2] = dr2 * ux, dr2 * uy, L_PROX * c1 + offset * c2
        J[i, 0, j3], J[i, 1, j3], J[i, 2, j3] = dr3 * ux, dr3 * uy, offset * c2
        if spread >= 0:                    # d u / d phi = (-s cos phi, -sin phi, 0)
            J[i, 0, spread], J[i, 1, spread] = -s * cp * reach, -sp * reach
    return p, J


def tip_rates_along(q, normals, offset: float = L_DIST) -> np.ndarray:
    """(8,) joint rates (rad/s) that move each finger's point at ``offset``
    at 1 m/s along its direction normals[i] (3 x 3, W): J_i^+ n_i, least
    squares per finger (F3's J is 3 x 2, with n in its plane), the tip
    Jacobian at q."""
    return _tip_rates_along(_check_q(q), np.asarray(normals, float).reshape(3, 3),
                            float(offset))


@njit(cache=True)
def _tip_rates_along(q, normals, offset):
    J_all = _tip_kinematics(q, offset)[1]
    sol = np.zeros(NUM_JOINTS)
    for i in range(3):
        cols = _FINGER_COLS[i, :_FINGER_NCOLS[i]]
        J = np.empty((3, cols.shape[0]))
        for c in range(cols.shape[0]):
            J[:, c] = J_all[i, :, cols[c]]
        x = np.linalg.solve(J.T @ J, J.T @ normals[i])
        for c in range(cols.shape[0]):
            sol[cols[c]] = x[c]
    return sol


@njit(cache=True)
def tip_targets(x_r, p_touch, normals, lo, hi):
    """(P, gate) of a fingertip reference: X_r (3, m) clamped to [lo, hi],
    the tip-centre targets P = p_touch + X_r n (3 x 3, W), and 1.0 per finger
    inside the stroke, 0.0 where clamped (its reference rate is zero)."""
    P, gate = np.empty((3, 3)), np.empty(3)
    for i in range(3):
        x = x_r[i]
        gate[i] = 1.0 if (x > lo and x < hi) else 0.0
        if x < lo:          # a NaN passes unclamped, as through np.minimum/maximum
            x = lo
        if x > hi:
            x = hi
        for j in range(3):
            P[i, j] = p_touch[i, j] + x * normals[i, j]
    return P, gate


@njit(cache=True)
def joint_reference(q, normals, offset, v_r, a_r, gate):
    """[q; v; a] (24): q and the joint rates and accelerations J_i^+ n_i X_r'
    and J_i^+ n_i X_r'' (tip_rates_along) of X_r' = ``v_r``, X_r'' = ``a_r``,
    each times ``gate`` (tip_targets)."""
    sol = _tip_rates_along(q, normals, offset)
    out = np.zeros(3 * NUM_JOINTS)
    out[:NUM_JOINTS] = q
    for i in range(3):
        v, a = v_r[i] * gate[i], a_r[i] * gate[i]
        for c in range(_FINGER_NCOLS[i]):
            col = _FINGER_COLS[i, c]
            out[NUM_JOINTS + col] = sol[col] * v
            out[2 * NUM_JOINTS + col] = sol[col] * a
    return out


# Each finger's joint columns (padded with -1) and how many it has.
_FINGER_COLS = np.array([list(FINGER_JOINTS[f]) + [-1] * (3 - len(FINGER_JOINTS[f]))
                         for f in FINGERS])
_FINGER_NCOLS = np.array([len(FINGER_JOINTS[f]) for f in FINGERS])


def hand_jacobian(q, offset: float = L_DIST) -> np.ndarray:
    """(9, 8) stacked [J_WF1; J_WF2; J_WF3] (m/rad, world frame) of the points
    of fingertip_position for f1, f2, f3 (the hand Jacobian J_h; the fingertip
    contact forces f_c (9,) map to joint torques as tau = J_h^T f_c)."""
    return np.vstack([fingertip_jacobian(q, f, offset) for f in FINGERS])


_ELBOWS = {"flexed": 1.0, "extended": -1.0}


# The IK's default tolerances (m off f3's plane; rad past a joint limit, clipped).
IK_TOL = 1e-9


def inverse_kinematics(p_target, finger: str, offset: float = L_DIST,
                       elbow: str = "flexed", check_limits: bool = True,
                       plane_tol: float = IK_TOL, limit_tol: float = IK_TOL
                       ) -> np.ndarray:
    """Closed-form IK: joint angles (rad) putting the point at `offset` (m)
    along `finger`'s distal link at p_target (m, palm = world frame).

    Returns (spread, proximal, distal) for f1/f2, (proximal, distal) for f3,
    i.e. the entries q[FINGER_JOINTS[finger]].

    The spread is the direction of the target's horizontal offset from the
    finger base (atan2); then eq. 14-15 are inverted as a planar two-link arm
    (lengths L_PROX and offset, fixed offsets q_i1, q_i2) about the proximal
    joint, which is L_KNUCKLE out along u(phi) at z = H_BASE.

    elbow: "flexed" (q3 + q_i2 > 0, the only branch the distal limit allows)
        or "extended" (the mirror branch, only useful with check_limits=False).
    check_limits: if True the solution must lie within LIM_SPREAD, LIM_PROX,
        LIM_DIST (+- limit_tol; values within the tolerance are clipped).
        For f1/f2 both spread branches (phi with the target in front of the
        knuckle, and phi + pi with it behind) are tried, in that order.
    plane_tol: for f3 (no spread joint) the target must satisfy
        |x - 0| <= plane_tol (m), i.e. lie in its finger plane.

    Raises ValueError (naming the target and finger) if the target is out of
    reach, out of f3's plane, or needs angles outside the joint limits.
    """
    _check_finger(finger)
    if elbow not in _ELBOWS:
        raise ValueError(f"elbow must be one of {tuple(_ELBOWS)}, got {elbow!r}")
    if not offset > 0:
        raise ValueError(f"offset must be > 0 m, got {offset}")
    p = np.asarray(p_target, dtype=float).reshape(-1)
    if p.shape != (3,):
        raise ValueError(f"p_target must be a 3-vector, got shape {p.shape}")
    i = FINGERS.index(finger)
    dx, dy, rho = _horizontal(p, i, plane_tol)
    out, info = np.empty(3), np.empty((2, 5))
    target = np.array([dx, dy, rho, float(p[2]) - H_BASE, float(offset), offset**2])
    n = _finger_ik(i, target, _ELBOWS[elbow], check_limits, limit_tol, out, info)
    if n > 0:
        return out[:n].copy()
    raise ValueError(f"{_target(p, finger)} is unreachable: " + "; ".join(
        _ik_reason(row, offset, limit_tol) for row in info[:-n]))


def hand_inverse_kinematics(P, offset: float = L_DIST) -> np.ndarray:
    """(8,) q: inverse_kinematics of every finger at once (flexed, within the
    limits), P (3, 3) the targets (row i: FINGERS[i]); the same values and
    errors, one compiled call (the fingertip reference runs it every step)."""
    P = np.asarray(P, dtype=float).reshape(3, 3)
    rows = np.array([_horizontal(P[i], i, math.inf) for i in range(3)])
    q, info = np.empty(NUM_JOINTS), np.empty((2, 5))
    if _hand_ik(P, rows, float(offset), offset**2, q, info) < 3 or abs(rows[2, 0]) > IK_TOL:
        for i, f in enumerate(FINGERS):      # the failing finger's error
            inverse_kinematics(P[i], f, offset)
    return q


@njit(cache=True)
def _hand_ik(P, rows, offset, offset_sq, q, info):
    """_finger_ik of the three fingers into q (8,): how many succeeded in a row."""
    out, target = np.empty(3), np.empty(6)
    target[4], target[5] = offset, offset_sq
    for i in range(3):
        target[0], target[1], target[2], target[3] = rows[i, 0], rows[i, 1], rows[i, 2], \
            P[i, 2] - H_BASE
        n = _finger_ik(i, target, 1.0, True, IK_TOL, out, info)
        if n <= 0:
            return i
        for k in range(n):
            q[_FINGER_COLS[i, k]] = out[k]
    return 3


def _target(p, finger: str) -> str:
    return f"target [{p[0]:.6g}, {p[1]:.6g}, {p[2]:.6g}] m for finger {finger!r}"


def _horizontal(p, i: int, plane_tol: float):
    """(dx, dy, rho): the target's horizontal offset from finger i's base and
    its length (Python's math.hypot, whose bits the compiled one does not
    share); F3's target must lie in its plane x = 0."""
    bx, by = _BASES_LIST[i]
    dx, dy = float(p[0]) - bx, float(p[1]) - by
    if i == 2 and abs(dx) > plane_tol:
        raise ValueError(
            f"{_target(p, 'f3')} is not in f3's plane x = 0 (|x| = {abs(dx):.3g} m "
            f"> {plane_tol:.3g} m); f3 has no spread joint")
    return dx, dy, math.hypot(dx, dy)


def _ik_reason(row, offset: float, limit_tol: float) -> str:
    """Why one spread candidate failed, from _finger_ik's info row
    [code, D2 or the solution (3), phi (nan: F3)]."""
    phi = None if math.isnan(row[4]) else row[4]
    if row[0] == 1:
        return (f"distance {np.sqrt(row[1]):.6g} m from the proximal joint is outside the "
                f"reach [{abs(L_PROX - offset):.6g}, {L_PROX + offset:.6g}] m"
                + ("" if phi is None else f" (spread {phi:.6g} rad)"))
    sol = row[1:4] if phi is not None else row[2:4]
    lims = ([] if phi is None else [("spread", LIM_SPREAD)]) + [
        ("proximal", LIM_PROX), ("distal", LIM_DIST)]
    return "joint limits violated: " + ", ".join(
        f"{n} {v:.6g} not in [{lo:.6g}, {hi:.6g}]" for v, (n, (lo, hi)) in zip(sol, lims)
        if not lo - limit_tol <= v <= hi + limit_tol)


_BASES_LIST = [tuple(FINGER_BASES[f].tolist()) for f in FINGERS]
_SPREAD_SIGN_A = np.array([_SPREAD_SIGN["f1"], _SPREAD_SIGN["f2"], 0.0])
_LIMITS_A = np.array([LIM_SPREAD, LIM_PROX, LIM_DIST])
_L_PROX_SQ = L_PROX**2


@njit(cache=True)
def _wrap_c(a):
    a = (a + math.pi) % (2 * math.pi) - math.pi
    return math.pi if abs(a + math.pi) <= 1e-15 else a


@njit(cache=True)
def _finger_ik(i, target, sgn, check, limit_tol, out, info):
    """inverse_kinematics of finger i (0-2) from ``target`` = [its horizontal
    offset from the finger's base (dx, dy, rho), its height b above the palm top,
    offset, offset**2]: n > 0 joint values in out[:n],
    or -k with k spread candidates tried, each failure in info[c] = [code (1:
    out of reach, 2: joint limits), D2 or the solution, phi]. Python's float
    and math semantics throughout (the reference bits of the uncompiled IK)."""
    dx, dy, rho, b, offset, offset_sq = target[0], target[1], target[2], target[3], \
        target[4], target[5]
    ncand = 1
    phis, ss = np.empty(2), np.empty(2)
    if i == 2:
        phis[0], ss[0] = math.nan, -dy
    elif rho < 1e-12:      # on the spread axis: any phi; take 0.
        phis[0], ss[0] = 0.0, rho
    else:
        phi0 = math.atan2(-_SPREAD_SIGN_A[i] * dx, dy)
        phis[0], ss[0], phis[1], ss[1] = _wrap_c(phi0), rho, _wrap_c(phi0 + math.pi), -rho
        ncand = 2
        if check:      # the boundary phi = -pi / 0 are the in-limit pi / 0
            for c in range(2):
                if abs(phis[c] + math.pi) <= limit_tol:
                    phis[c] = math.pi
                elif abs(phis[c]) <= limit_tol:
                    phis[c] = 0.0
    for c in range(ncand):
        info[c, 4] = phis[c]
        a = ss[c] - L_KNUCKLE
        D2 = a * a + b * b
        cb = (D2 - _L_PROX_SQ - offset_sq) / (2 * L_PROX * offset)
        if abs(cb) > 1 + 1e-12:
            info[c, 0], info[c, 1] = 1.0, D2
            continue
        cb = -1.0 if -1.0 > cb else cb
        beta = sgn * math.acos(1.0 if 1.0 < cb else cb)     # q3 + q_i2
        t1 = math.atan2(b, a) - math.atan2(offset * math.sin(beta),
                                           L_PROX + offset * math.cos(beta))
        info[c, 0], info[c, 1], info[c, 2], info[c, 3] = 2.0, phis[c], \
            _wrap_c(t1 - Q_OFF_PROX), _wrap_c(beta - Q_OFF_DIST)
        first = 1 if i == 2 else 0
        ok = True
        for k in range(first, 3):
            v, lo, hi = info[c, 1 + k], _LIMITS_A[k, 0], _LIMITS_A[k, 1]
            ok = ok and (not check or lo - limit_tol <= v <= hi + limit_tol)
        if ok:
            for k in range(first, 3):
                v, lo, hi = info[c, 1 + k], _LIMITS_A[k, 0], _LIMITS_A[k, 1]
                if check:      # Python's min(max(v, lo), hi)
                    v = lo if lo > v else v
                    v = hi if hi < v else v
                out[k - first] = v
            return 3 - first
    return -ncand


def inverse_kinematics_batch(P, finger: str, offset: float = L_DIST, limit_tol: float = IK_TOL,
                             plane_tol: float = IK_TOL):
    """inverse_kinematics for many targets at once: P (N, 3) m -> (Q, ok), Q the
    (N, 3) (F3: (N, 2)) joint angles (rad) of the flexed branch within the
    joint limits (the same branch and values the scalar function returns) and
    ok (N,) where such a solution exists. For the grasp planner's search."""
    P = np.atleast_2d(np.asarray(P, float))
    d = P[:, :2] - FINGER_BASES[finger]
    b = P[:, 2] - H_BASE
    lims = [LIM_PROX, LIM_DIST] if finger == "f3" else [LIM_SPREAD, LIM_PROX, LIM_DIST]
    if finger == "f3":
        branches = [(None, -d[:, 1], np.abs(d[:, 0]) <= plane_tol)]
    else:
        rho = np.hypot(d[:, 0], d[:, 1])
        phi0 = np.arctan2(-_SPREAD_SIGN[finger] * d[:, 0], d[:, 1])
        branches = [(_snap(_wrap_array(phi0), limit_tol), rho, rho >= 1e-12),
                    (_snap(_wrap_array(phi0 + np.pi), limit_tol), -rho, rho >= 1e-12)]
    Q = np.zeros((len(P), len(lims)))
    ok = np.zeros(len(P), bool)
    for phi, s, usable in branches:
        a = s - L_KNUCKLE
        c = (a * a + b * b - L_PROX**2 - offset**2) / (2 * L_PROX * offset)
        beta = np.arccos(np.clip(c, -1.0, 1.0))
        t1 = np.arctan2(b, a) - np.arctan2(offset * np.sin(beta), L_PROX + offset * np.cos(beta))
        sol = [_wrap_array(t1 - Q_OFF_PROX), _wrap_array(beta - Q_OFF_DIST)]
        if phi is not None:
            sol = [phi] + sol
        sol = np.column_stack(sol)
        within = np.all([(sol[:, k] >= lo - limit_tol) & (sol[:, k] <= hi + limit_tol)
                         for k, (lo, hi) in enumerate(lims)], axis=0)
        take = usable & (np.abs(c) <= 1 + 1e-12) & within & ~ok
        Q[take] = np.clip(sol[take], [lo for lo, _ in lims], [hi for _, hi in lims])
        ok |= take
    return Q, ok


def _wrap_array(a):
    a = (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi
    return np.where(np.abs(a + np.pi) <= 1e-15, np.pi, a)


def _snap(phi, tol):
    """The spread's boundary values -pi / 0 are the in-limit pi / 0."""
    return np.where(np.abs(phi + np.pi) <= tol, np.pi, np.where(np.abs(phi) <= tol, 0.0, phi))


def _u_batch(Q8, finger: str) -> np.ndarray:
    if finger == "f3":
        return np.tile([0.0, -1.0, 0.0], (len(Q8), 1))
    phi = Q8[:, FINGER_JOINTS[finger][0]]
    sgn = _SPREAD_SIGN[finger]
    return np.column_stack([-sgn * np.sin(phi), np.cos(phi), np.zeros(len(Q8))])


def proximal_joint_positions_batch(Q8, finger: str) -> np.ndarray:
    """(N, 3): proximal_joint_position for each row of Q8 (N, 8)."""
    Q8 = np.atleast_2d(Q8)
    return np.array([*FINGER_BASES[finger], H_BASE]) + L_KNUCKLE * _u_batch(Q8, finger)


def fingertip_positions_batch(Q8, finger: str, offsets) -> np.ndarray:
    """(N, len(offsets), 3): points at ``offsets`` (m) along finger's distal link
    axis for each row of Q8 (N, 8); offset 0 is the distal joint."""
    Q8 = np.atleast_2d(Q8)
    idx = FINGER_JOINTS[finger]
    q2, q3 = Q8[:, idx[-2]], Q8[:, idx[-1]]
    u = _u_batch(Q8, finger)
    base = np.array([*FINGER_BASES[finger], H_BASE]) + L_KNUCKLE * u
    t1 = q2 + Q_OFF_PROX
    t2 = t1 + q3 + Q_OFF_DIST
    p_joint = base + L_PROX * (np.cos(t1)[:, None] * u + np.sin(t1)[:, None] * _Z)
    axis = np.cos(t2)[:, None] * u + np.sin(t2)[:, None] * _Z
    return p_joint[:, None, :] + np.asarray(offsets, float)[None, :, None] * axis[:, None, :]

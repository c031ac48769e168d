"""The paper's hand's grasp planner: where its three fingers touch the object
(pure numpy, its closed-form inverse kinematics).

Frames: W = palm frame (z along the palm normal). n_i is the *push direction*
of finger i: the unit inward normal of the object's surface at the contact,
along which the finger's force is regulated. F3 moves in its plane x = 0.

Grasp geometries (``GEOMETRIES``; the setup picks, per object, the one with the
largest friction margin):

- ``radial`` (sphere, vertical cylinder): normals at 120 deg in the horizontal
  plane, balanced with no friction at equal normal forces, at the sphere's
  equator or anywhere along the cylinder's side.
- ``two_against_one`` (box): F1 and F2 side by side on the +y face pushing -y,
  F3 on the -y face pushing +y, all at one height, F1 and F2 at x = -/+x_c:
  balanced with no friction when F3 = F1 + F2 (the normal-force ratio
  1 : 1 : 2 of ``force_ratio``).
- ``pinch`` (box): F1 and F2 pinch the +-x faces, F3 pushes the -y face. Face
  normals of a box cannot balance this, so F3's push is carried by F1's and
  F2's friction, F_d / 2 each: the grasp needs mu > 1/2.

The object's y position on the pedestal, the contact height and (box) the
contacts' offset along the face are searched; a placement must reach every
pose (pre-grasp, touch, ``press_depth`` inside, the manipulate motions) within
joint limits with margin ``LIMIT_MARGIN``, keep the phalanges out of the
object, the fingertip contact patches ``edge_margin`` inside the faces, and the
F1/F2 tips at least ``MIN_SPREAD_LEVER`` from their spread axes (the spread
joint is singular with the tip above it). The one kept has the largest
joint-limit clearance.
"""
import dataclasses
import functools

import numpy as np

from ...grasp_planning import GEOMETRIES, GraspPlan, balanced_force_ratio, \
    object_half_height, pressure_depth
from ...object_kinematics import rotation_exp
from . import kinematics as kin

MIN_SPREAD_LEVER = 0.012    # m, horizontal tip distance from the F1/F2 spread axes
PEDESTAL_HEIGHTS = (0.08, 0.07, 0.06, 0.09, 0.05, 0.10)   # m, tried in order for "auto"
LIMIT_MARGIN = 0.03         # rad, joint-limit clearance over the whole stroke


def plan_grasp(shape: str, size, pedestal_height: float, gap: float,
               press_depth: float = 0.005, motions=(), geometry: str | None = None,
               edge_margin: float = 0.008) -> GraspPlan:
    """The best placement of ``geometry`` (default: the shape's first).
    ``motions``: object displacements (dp (3) m, dr (3) rotation vector rad,
    W frame, about the COM) the grasp must also reach within joint limits with
    the contacts carried along (the manipulate phase's X_do). ``edge_margin``
    (m): how far inside a box face's edges the tip-sphere centres stay (the
    contact patch's radius). Raises ValueError if there is none."""
    key = tuple((tuple(np.round(dp, 5)), tuple(np.round(dr, 5))) for dp, dr in motions)
    return _plan_cached(shape, tuple(float(x) for x in size), float(pedestal_height),
                        float(gap), round(float(press_depth), 4), key,
                        geometry or GEOMETRIES[shape][0], round(float(edge_margin), 4))


@functools.lru_cache(maxsize=256)
def _plan_cached(shape, size, pedestal_height, gap, press_depth, motions, geometry,
                 edge_margin) -> GraspPlan:
    if geometry not in GEOMETRIES[shape]:
        raise ValueError(f"a {shape} has no {geometry!r} grasp (allowed: "
                         f"{', '.join(GEOMETRIES[shape])})")
    z_o = kin.H_BASE + pedestal_height + object_half_height(shape, size)
    candidates, contacts, n_W = _placements(shape, size, geometry, edge_margin)
    pairs = [(c, z) for c in candidates for z in _contact_heights(shape, size, z_o)]
    if not pairs:
        raise ValueError(f"no {geometry} placement fits a {shape} {list(size)} m")
    p_WC = np.array([contacts(c, z) for c, z in pairs])                # (N, 3, 3)
    p_WO = np.array([[0.0, c[0], z_o] for c, _ in pairs])              # (N, 3)
    margin, why, still = _search(p_WC, p_WO, n_W, shape, size, gap, press_depth, motions)
    if not np.isfinite(margin).any():
        message = (f"no reachable, well-conditioned {geometry} grasp of a {shape} "
                   f"{list(size)} m on a {pedestal_height} m pedestal ({why})")
        if motions and np.isfinite(still).any():
            ok = np.isfinite(still)
            raise MotionOutOfReach(message, *(
                _motion_reach(p_WC[ok], p_WO[ok], n_W, press_depth, motions, part)
                for part in (0, 1)))
        raise ValueError(message)
    k = int(np.argmax(np.where(np.isfinite(margin), margin, -np.inf)))
    plan = _plan(p_WO[k], p_WC[k], n_W, shape, size, gap, geometry)
    ratio, friction = balanced_force_ratio(plan.p_WC, plan.p_WO, plan.n_W)
    return dataclasses.replace(plan, force_ratio=ratio, friction_needed=friction)


def _search(p_WC, p_WO, n_W, shape, size, gap, press_depth, motions):
    """Every candidate at once: (joint-limit margin (N,) rad, nan where the
    candidate is not usable; a summary of why candidates were not; the margin
    the candidates would have with no motion, the same way): each pose within
    reach and limits, the phalanges clear of the object, the F1/F2 tips away
    from their spread axes, the margin at least LIMIT_MARGIN."""
    touch = p_WC - kin.TIP_RADIUS * n_W                  # tip-sphere centres, (N, 3, 3)
    poses = {"pre-grasp": touch - gap * n_W, "touch": touch,
             "pressed": touch + press_depth * n_W}
    still = len(poses)
    poses.update(_moved_poses(touch + press_depth * n_W, p_WO, motions))
    Q, reach = {}, {}
    for name, targets in poses.items():
        Q[name], reach[name] = _ik_batch(targets)
    clear = _links_clear_batch((Q["pre-grasp"], Q["touch"]), p_WO, shape, size)
    lever = _spread_lever_batch((touch, poses["pre-grasp"])) >= MIN_SPREAD_LEVER
    names = list(poses)
    out = []
    for kept in (names, names[:still]):
        checks = {"out of reach or joint limits": np.all([reach[k] for k in kept], axis=0),
                  "a phalanx through the object": clear,
                  "F1/F2 tips over their spread axes": lever}
        all_q = np.stack([Q[k] for k in kept])           # (poses, N, 8)
        margin = np.min(np.minimum(all_q - kin.JOINT_LOWER, kin.JOINT_UPPER - all_q),
                        axis=(0, 2))
        checks[f"within {LIMIT_MARGIN} rad of a joint limit"] = margin >= LIMIT_MARGIN
        usable = np.all(list(checks.values()), axis=0)
        out.append((np.where(usable, margin, np.nan), "; ".join(
            f"{name}: {np.count_nonzero(~c)} of {len(c)}" for name, c in checks.items()
            if not c.all())))
    return out[0][0], out[0][1], out[1][0]


class MotionOutOfReach(ValueError):
    """Grasps of the object exist, but none keeps the moved object (the
    manipulate motions) in reach. ``lift_scale`` (``roll_scale``): the largest
    share of the motions' translation (rotation), the other part as asked, in
    a halving series, that some of those grasps reach (0 if none)."""

    def __init__(self, message: str, lift_scale: float, roll_scale: float):
        super().__init__(message)
        self.lift_scale, self.roll_scale = lift_scale, roll_scale


# Shares of a motion's part tried when it is out of reach: 1/2, 1/4, ... (each a
# batch IK of the grasps that reach the object still).
MOTION_SCALES = tuple(0.5 ** k for k in range(1, 11))


def _motion_reach(p_WC, p_WO, n_W, press_depth, motions, part: int) -> float:
    """The largest of MOTION_SCALES by which the motions' ``part`` (0: dp, 1:
    dr) scaled, the other as asked, leaves some candidate's pressed tips, carried
    along, in reach and LIMIT_MARGIN inside the joint limits (0 if none)."""
    pressed = p_WC - kin.TIP_RADIUS * n_W + press_depth * n_W
    for scale in MOTION_SCALES:
        scaled = [(scale * np.asarray(dp) if part == 0 else dp,
                   scale * np.asarray(dr) if part == 1 else dr) for dp, dr in motions]
        ok, margin = np.ones(len(p_WC), bool), np.full(len(p_WC), np.inf)
        for targets in _moved_poses(pressed, p_WO, scaled).values():
            q, reach = _ik_batch(targets)
            ok &= reach
            margin = np.minimum(margin, np.min(np.minimum(q - kin.JOINT_LOWER,
                                                          kin.JOINT_UPPER - q), axis=1))
        if (ok & (margin >= LIMIT_MARGIN)).any():
            return scale
    return 0.0


def _moved_poses(pressed, p_WO, motions) -> dict:
    """The pressed tip centres carried by each object motion, half-way and full."""
    out = {}
    for m, (dp, dr) in enumerate(motions):
        for frac in (0.5, 1.0):
            R = rotation_exp(frac * np.asarray(dr))
            p_o = p_WO + frac * np.asarray(dp)
            out[f"moved {m} {frac}"] = p_o[:, None, :] + (pressed - p_WO[:, None, :]) @ R.T
    return out


def _ik_batch(targets):
    """(Q (N, 8), ok (N,)) of the three fingers' tip-sphere centres (N, 3, 3)."""
    Q = np.zeros((len(targets), kin.NUM_JOINTS))
    ok = np.ones(len(targets), bool)
    for i, f in enumerate(kin.FINGERS):
        q, reach = kin.inverse_kinematics_batch(targets[:, i], f, kin.L_TIP_CENTER)
        Q[:, list(kin.FINGER_JOINTS[f])] = q
        ok &= reach
    return Q, ok


def _links_clear_batch(Qs, p_WO, shape, size, clearance: float = 0.001) -> np.ndarray:
    """(N,) no phalanx (its axis inflated by the capsule radius) enters the object
    at any of the poses Qs, except the last 2 cm of the distal link."""
    link_r = kin.LINK_RADIUS + clearance
    along_proximal = np.linspace(0.0, 1.0, 8)[None, :, None]
    along_distal = np.linspace(0.0, kin.L_DIST - 0.02, 6)
    clear = np.ones(len(p_WO), bool)
    for Q in Qs:
        for f in kin.FINGERS:
            a = kin.proximal_joint_positions_batch(Q, f)[:, None, :]
            distal = kin.fingertip_positions_batch(Q, f, along_distal)
            pts = np.concatenate([a + along_proximal * (distal[:, :1] - a), distal], axis=1)
            d = pts - p_WO[:, None, :]
            if shape == "box":
                inside = np.all(np.abs(d) < np.asarray(size) / 2 + link_r, axis=2)
            elif shape == "sphere":
                inside = np.linalg.norm(d, axis=2) < size[0] + link_r
            else:
                inside = (np.hypot(d[..., 0], d[..., 1]) < size[0] + link_r) & \
                    (np.abs(d[..., 2]) < size[1] / 2 + link_r)
            clear &= ~inside.any(axis=1)
    return clear


def _spread_lever_batch(tip_sets) -> np.ndarray:
    """(N,) smallest horizontal distance of the F1/F2 tip centres from their spread axes."""
    lever = np.full(len(tip_sets[0]), np.inf)
    for tips in tip_sets:
        for i, f in enumerate(("f1", "f2")):
            axis = np.asarray(kin.FINGER_BASES[f])
            lever = np.minimum(lever, np.linalg.norm(tips[:, i, :2] - axis, axis=1))
    return lever


def _placements(shape, size, geometry, edge_margin):
    """(candidate placements c = (y_o, offset), contacts(c, z_c) -> (3, 3) p_WC,
    push directions n_W) of one geometry."""
    if shape != "box":
        R = size[0]
        c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
        n_W = np.array([[c, -s, 0.0], [-c, -s, 0.0], [0.0, 1.0, 0.0]])
        candidates = [(y, 0.0) for y in np.arange(-0.04, 0.0605, 0.001)]
        return candidates, (lambda c, z_c: np.array([0.0, c[0], z_c]) - R * n_W), n_W
    hx, hy = size[0] / 2, size[1] / 2
    if geometry == "two_against_one":
        n_W = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 1.0, 0.0]])
        # F1/F2 at x = -/+x_c on the +y face; their planes stand at x = -/+FINGER_X,
        # so x_c near FINGER_X keeps the spread small and in-plane pushing.
        offsets = np.arange(0.0, hx - edge_margin + 1e-9, 0.001)
        candidates = [(y, x) for y in np.arange(-0.03, 0.0505, 0.002) for x in offsets]

        def contacts(c, z_c):
            return np.array([[-c[1], c[0] + hy, z_c], [c[1], c[0] + hy, z_c],
                             [0.0, c[0] - hy, z_c]])
        return candidates, contacts, n_W
    n_W = np.array([[1.0, 0, 0], [-1.0, 0, 0], [0, 1.0, 0]])
    # F1/F2 touch the +-x faces at y_o + dy (|dy| <= span keeps the patch on the face).
    span = hy - edge_margin
    if span < 0:
        raise ValueError(f"box face {2 * hy} m along y is too narrow for the fingertip")
    offsets = np.linspace(-span, span, max(2, int(span / 0.002) + 1))
    candidates = [(y, dy) for y in np.arange(-0.03, 0.0505, 0.004) for dy in offsets]

    def contacts(c, z_c):
        return np.array([[-hx, c[0] + c[1], z_c], [hx, c[0] + c[1], z_c],
                         [0.0, c[0] - hy, z_c]])
    return candidates, contacts, n_W


def _contact_heights(shape, size, z_o):
    """Contact heights (m, W z): the sphere's equator; anywhere on the side of a
    box or cylinder (2 mm clear of the edges)."""
    if shape == "sphere":
        return [z_o]
    hz = object_half_height(shape, size)
    lo, hi = z_o - hz + kin.TIP_RADIUS + 0.002, z_o + hz - kin.TIP_RADIUS - 0.002
    return np.linspace(lo, hi, max(2, int((hi - lo) / 0.004) + 1)) if hi > lo else [z_o]


def _plan(p_WO, p_WC, n_W, shape, size, gap, geometry) -> GraspPlan:
    p_WT_touch = p_WC - kin.TIP_RADIUS * n_W
    p_WT_pre = p_WT_touch - gap * n_W
    q_touch = _ik_all(p_WT_touch, "touch")
    q_pre = _ik_all(p_WT_pre, "pre-grasp")
    return GraspPlan(p_WO, p_WC, n_W, p_WT_touch, p_WT_pre, q_pre, q_touch,
                     pressure_depth(shape, size), geometry, np.ones(3), 0.0)


def _ik_all(p_WT, what: str) -> np.ndarray:
    q = np.zeros(kin.NUM_JOINTS)
    for i, f in enumerate(kin.FINGERS):
        try:
            q[list(kin.FINGER_JOINTS[f])] = kin.inverse_kinematics(
                p_WT[i], f, offset=kin.L_TIP_CENTER)
        except ValueError as e:
            raise ValueError(f"{what} pose: {e}") from None
    return q

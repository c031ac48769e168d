"""Metrics computed from logs only (pure numpy), so CLI, notebooks and tests agree.

Names and units: docs/design.md, section 4; the suffix gives the unit.
"""
from __future__ import annotations

import numpy as np

from .object_kinematics import orientation_error, quaternion_to_rotation, rotation_exp


def joint_metrics(t, q, q_target, q_desired, tau) -> dict:
    """Joint-tracking metrics.

    t: (N,) s; q: (N, n) rad; q_target: (n,) the step's final value;
    q_desired: (N, n) the reference the controller tracked; tau: (N, n) N m.

    - settling_time_s: last time any joint is outside 2% of its step (from q(0)).
    - settled: whether the run ends inside that band; if not, settling_time_s
      is the last sample's time (a lower bound, not a settling time).
    - overshoot_rad: largest excursion past any target, in the step's direction.
    - final_error_rad: max over joints of mean |q - q_target| over the last 10%.
    - rms_error_rad: RMS of q - q_desired over all joints and samples.
    - torque_tv: total variation of tau per second, summed over joints (N m/s).
    """
    t, q, tau = np.asarray(t), np.asarray(q), np.asarray(tau)
    q_target = np.asarray(q_target)
    step = q_target - q[0]
    err = q - q_target
    band = 0.02 * np.maximum(np.abs(step), 1e-12)
    outside = np.any(np.abs(err) > band, axis=1)
    settling = float(t[np.nonzero(outside)[0][-1]]) if outside.any() else 0.0
    past = np.sign(step) * err
    overshoot = float(max(0.0, past.max()))
    tail = t >= t[0] + 0.9 * (t[-1] - t[0])
    final = float(np.max(np.mean(np.abs(err[tail]), axis=0)))
    rms = float(np.sqrt(np.mean((q - q_desired) ** 2)))
    span = max(t[-1] - t[0], 1e-12)
    tv = float(np.sum(np.abs(np.diff(tau, axis=0))) / span)
    return {"settling_time_s": settling, "settled": bool(not outside[-1]),
            "overshoot_rad": overshoot, "final_error_rad": final, "rms_error_rad": rms,
            "torque_tv": tv}


def all_finite(metrics: dict) -> bool:
    return all(np.isfinite(v) for v in metrics.values() if isinstance(v, (int, float)))


def settled_forces(t, fn, t_grasp) -> np.ndarray:
    """Per finger, mean F_n (N) over the last 20% of the hold (t >= t_grasp)."""
    t, fn = np.asarray(t), np.asarray(fn)
    th, fh = t[t >= t_grasp], fn[t >= t_grasp]
    if th.size == 0:
        return np.full(fn.shape[1], np.nan)
    return fh[th >= th[0] + 0.8 * (th[-1] - th[0])].mean(axis=0)


def left_friction_cone(margin: float):
    """Whether a friction margin (mu F_n - |f_t|, N) is below 0: a contact force
    outside its cone; nan if there is no margin to tell by. A diagnostic of the
    contact model's friction (a point contact sliding sits on its cone, a
    hydroelastic patch sliding as fast does not), not of slip: contact_slip and
    object_motion_in_hand say whether the object moves in the hand."""
    return float("nan") if np.isnan(margin) else bool(margin < 0)


def finger_force_errors(t, fn, desired_force, t_grasp) -> np.ndarray:
    """Per finger |mean F_n - F_d,i| (N) over the last 20% of the hold
    (settled_forces): force_ss_error_n is their max."""
    return np.abs(settled_forces(t, fn, t_grasp) - desired_force)


def grasp_metrics(t, fn, ft_norm, mu, desired_force, t_grasp, dropped: bool) -> dict:
    """Grasp-force metrics over the hold (t >= t_grasp, force control on).

    t: (N,) s; fn: (N, 3) normal force per finger (N); ft_norm: (N, 3) |tangential|
    (N); mu: friction coefficient; desired_force: each finger's target (N, (3,)
    or one for all).

    - force_ss_error_n: max over fingers of |mean F_n - F_d,i| over the last 20%.
    - force_overshoot_n: max over fingers of (peak F_n - settled F_n), the
      settled value being that last-20% mean: the step-response overshoot. The
      peak is taken on F_n averaged over 20 ms, so the ripple of the contact
      mesh (std ~0.02-0.04 N, single-sample spikes to 0.1 N) is not counted.
    - force_rise_time_s: time after t_grasp until every finger has reached 90%
      of its settled value.
    - min_friction_margin_n: min of mu F_n - |f_t| over the fingers, from the
      rise time to the end (the established grasp).
    - object_dropped: whether the run stopped because the object left the grasp.
    - left_friction_cone: whether a contact force left its friction cone
      (min_friction_margin_n < 0; a diagnostic, see left_friction_cone); nan
      when the hold is too short to tell.
    """
    t, fn, ft_norm = np.asarray(t), np.asarray(fn), np.asarray(ft_norm)
    hold = t >= t_grasp
    th, fh, fth = t[hold], fn[hold], ft_norm[hold]
    if th.size < 10:
        nan = float("nan")
        return {"force_ss_error_n": nan, "force_overshoot_n": nan, "force_rise_time_s": nan,
                "object_dropped": bool(dropped), "min_friction_margin_n": nan,
                "left_friction_cone": nan}
    settled = settled_forces(th, fh, t_grasp)
    ss = float(np.max(finger_force_errors(th, fh, desired_force, t_grasp)))
    dt = max(float(np.median(np.diff(th))), 1e-9)
    width = max(1, int(round(0.02 / dt)))
    kernel = np.ones(width) / width
    smooth = np.column_stack([np.convolve(fh[:, i], kernel, mode="valid")
                              for i in range(fh.shape[1])])
    overshoot = float(max(0.0, np.max(smooth.max(axis=0) - settled)))
    reached = fh >= 0.9 * settled
    first = [np.argmax(reached[:, i]) if reached[:, i].any() else th.size - 1
             for i in range(fh.shape[1])]
    k_rise = int(max(first))
    rise = float(th[k_rise] - t_grasp)
    margin = float(np.min(mu * fh[k_rise:] - fth[k_rise:]))
    return {"force_ss_error_n": ss, "force_overshoot_n": overshoot, "force_rise_time_s": rise,
            "object_dropped": bool(dropped), "min_friction_margin_n": margin,
            "left_friction_cone": left_friction_cone(margin)}


def object_tracking_errors(t, object_state, desired_motion, t_start):
    """Position (m) and orientation (rad, rotation vector of R R_d^T, W frame)
    errors of the object from t_start on, against X_do(t) applied to the pose
    at t_start (as the controller latches it). Returns (t, e_p (N,3), e_R (N,3))."""
    t = np.asarray(t)
    k = t >= t_start - 1e-9
    i0 = int(np.argmax(k))
    p0 = object_state[i0, 4:7]
    R0 = quaternion_to_rotation(object_state[i0, :4])
    e_p = object_state[k, 4:7] - (p0 + desired_motion[k, 0:3])
    e_R = np.array([orientation_error(quaternion_to_rotation(x[:4]), rotation_exp(d[3:6]) @ R0)
                    for x, d in zip(object_state[k], desired_motion[k])])
    return t[k], e_p, e_R


def manipulation_metrics(t, e_p, e_R, fn, ft_norm, mu, desired_force, dropped) -> dict:
    """Over the manipulate window (arrays already cut to it):
    pos_rms_mm / ori_rms_rad: RMS of |e_p| (mm) and |e_R| (rad);
    pos_final_mm / ori_final_rad: mean |e| over the last 10% (the hold);
    min_friction_margin_n: min of mu F_n - |f_t| over fingers and time;
    left_friction_cone: whether that margin is < 0 (a diagnostic);
    force_ss_error_n: max over fingers of |mean F_n - F_d| over the last 20%."""
    t = np.asarray(t)
    if t.size < 10:
        nan = float("nan")
        return {"pos_rms_mm": nan, "pos_final_mm": nan, "ori_rms_rad": nan,
                "ori_final_rad": nan, "object_dropped": bool(dropped),
                "min_friction_margin_n": nan, "left_friction_cone": nan,
                "force_ss_error_n": nan}
    ep = np.linalg.norm(e_p, axis=1) * 1e3
    er = np.linalg.norm(e_R, axis=1)
    last10 = t >= t[0] + 0.9 * (t[-1] - t[0])
    last20 = t >= t[0] + 0.8 * (t[-1] - t[0])
    margin = float(np.min(mu * fn - ft_norm))
    return {"pos_rms_mm": float(np.sqrt(np.mean(ep ** 2))),
            "pos_final_mm": float(np.mean(ep[last10])),
            "ori_rms_rad": float(np.sqrt(np.mean(er ** 2))),
            "ori_final_rad": float(np.mean(er[last10])),
            "object_dropped": bool(dropped),
            "min_friction_margin_n": margin, "left_friction_cone": left_friction_cone(margin),
            "force_ss_error_n": float(np.max(np.abs(fn[last20].mean(axis=0) - desired_force)))}


# N: a finger touches the object when its normal force is above this (the contact
# point of a lighter touch is the mesh's noise, not where the finger holds).
IN_CONTACT_N = 0.5


def object_motion_in_hand(t, object_state, t0: float, t1: float = np.inf) -> dict:
    """How the object moved in the hand over [t0, t1] (s). The palm frame P is
    the world W (the palm is welded to it), so its pose in P is its logged pose.

    t: (N,) s; object_state: (N, 13) [q_wxyz, p_WO, w_WO, v_WO].
    - object_translation_mm: the largest |p_PO(t) - p_PO(t0)|.
    - object_rotation_deg: the largest angle of R_PO(t) R_PO(t0)^T.
    Both nan when the window holds no sample."""
    t, x = np.asarray(t), np.asarray(object_state)
    k = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if not k.any():
        return {"object_translation_mm": float("nan"), "object_rotation_deg": float("nan")}
    x = x[k]
    R0 = quaternion_to_rotation(x[0, :4])
    angles = [np.linalg.norm(orientation_error(quaternion_to_rotation(q), R0)) for q in x[:, :4]]
    return {"object_translation_mm": float(1e3 * np.max(np.linalg.norm(x[:, 4:7] - x[0, 4:7],
                                                                        axis=1))),
            "object_rotation_deg": float(np.degrees(np.max(angles)))}


def contact_slip(t, object_state, tip_centers, normals, fn, t0: float, t1: float = np.inf,
                 in_contact: float = IN_CONTACT_N) -> dict:
    """How far each touching fingertip slid over the object's surface in [t0, t1].

    tip_centers: (N, fingers, 3) p_WT_i, the tip spheres' centres (m, W; the
    hand's kinematics at the logged q); normals: (N, 3 * fingers) n_i, the
    push directions into the object (W); fn: (N, fingers) F_n,i (N). In the
    object's frame O the tip is p_OT_i = R_WO^T (p_WT_i - p_WO): where on the
    object finger i is, whatever the object does in the hand. From finger i's
    first touching instant t_i in the window (F_n,i > in_contact), its slip is
    the displacement p_OT_i(t) - p_OT_i(t_i) less its part along the normal
    n_i(t_i) (the press deepening as the force changes); contact_slip_mm is the
    largest over the fingers and the touching instants. A tip rolling on the
    surface moves its centre too, and that changes the grasp as much. It reads
    the hand's and the object's motion only (no contact force, no patch), so a
    point contact and a hydroelastic patch are judged alike. 0 when no finger
    touches in the window, nan when it holds no sample."""
    t, x = np.asarray(t), np.asarray(object_state)
    k = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    if not k.any():
        return {"contact_slip_mm": float("nan")}
    x, fn, tips = x[k], np.asarray(fn)[k], np.asarray(tip_centers)[k]
    n_W = np.asarray(normals)[k].reshape(tips.shape)
    R = np.array([quaternion_to_rotation(q) for q in x[:, :4]])
    p_O = np.einsum("nji,nfj->nfi", R, tips - x[:, None, 4:7])      # R^T (p_WT - p_WO)
    worst = 0.0
    for i in range(fn.shape[1]):
        touching = np.nonzero(fn[:, i] > in_contact)[0]
        if touching.size == 0:
            continue
        first = touching[0]
        n_O = R[first].T @ n_W[first, i]
        n_O = n_O / max(np.linalg.norm(n_O), 1e-12)
        d = p_O[touching, i] - p_O[first, i]
        tangential = d - np.outer(d @ n_O, n_O)
        worst = max(worst, float(np.max(np.linalg.norm(tangential, axis=1))))
    return {"contact_slip_mm": 1e3 * worst}


def torque_metrics(tau, limits) -> dict:
    """What the actuators applied, tau (N, n) N m against their effort limits (n,):
    peak_torque_nm, the largest |tau|; saturated_fraction, the share of steps
    with any actuator at its limit."""
    tau = np.abs(np.asarray(tau))
    if tau.size == 0:
        return {"peak_torque_nm": float("nan"), "saturated_fraction": float("nan")}
    at_limit = np.any(tau >= np.asarray(limits) * (1 - 1e-9), axis=1)
    return {"peak_torque_nm": float(tau.max()), "saturated_fraction": float(at_limit.mean())}


def drift_metrics(t, p_WO, t_hold: float, t_withdraw: float) -> dict:
    """How far the object moved (mm): object_drift_mm, the largest distance of
    its COM p_WO (N, 3) from where it was at ``t_hold`` (the grip holding at
    its force) until the support is withdrawn at ``t_withdraw``;
    support_removed_drift_mm, the largest distance from where it was at
    ``t_withdraw`` until the end (nan if the run ended before)."""
    t, p = np.asarray(t), np.asarray(p_WO)

    def largest_move(t0, t1):
        k = (t >= t0) & (t <= t1)
        if not k.any() or not np.isfinite(t0):
            return float("nan")
        return float(1e3 * np.max(np.linalg.norm(p[k] - p[k][0], axis=1)))
    after = largest_move(t_withdraw, t[-1]) if t[-1] > t_withdraw else float("nan")
    return {"object_drift_mm": largest_move(t_hold, t_withdraw),
            "support_removed_drift_mm": after}

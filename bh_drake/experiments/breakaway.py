"""The BH8-280's breakaway (hand.model bh8_280): a power grasp that wraps a cylinder.

The flexion motors close on a cylinder welded across the palm: the proximal
links are stopped by it, their clutches break away, the proximal joints hold
and the distal links keep closing around it; then the motors reopen the
fingers and the clutches reset. The spread motor holds the spread at 0.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.controllers import PidController
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, Saturation

from .. import bh8
from ..config import Config, ConfigError
from ..diagrams import AddBh8Transmission, AddJointReference
from ..kinematics import H_BASE
from ..simulation import simulate
from ..station import AddHandStation
from ..trajectories import quintic_there_and_back
from ..visualization import start_recording, write_replay
from .common import RunStatus, raise_if_failed, write_metrics


@dataclass
class BreakawayRun:
    """Logs every plant step: t (s), q (N, 8) rad, engaged (N, 3) clutch state,
    u (N, 4) motor torques (N m)."""
    t: np.ndarray
    q: np.ndarray
    engaged: np.ndarray
    u: np.ndarray
    status: RunStatus
    metrics: dict


def build_breakaway_diagram(cfg: Config, cylinder: bool = True, meshcat=None):
    """The motors' PD (breakaway.kp, kd, on w = P q) on a close-hold-reopen motor
    reference -> the motor limit -> Bh8Transmission -> station (at
    breakaway.time_step), with the cylinder welded across the palm (``cylinder``
    False: free closing). Returns (diagram, station, logs, hook)."""
    if cfg.hand.model != "bh8_280":
        raise ConfigError("hand.model", cfg.hand.model, "bh8_280 (breakaway is the real hand's)")
    b_cfg = cfg.breakaway
    builder = DiagramBuilder()
    size = (b_cfg.radius, b_cfg.length)
    X_WF = RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2),
                          [0.0, 0.0, H_BASE + b_cfg.gap + b_cfg.radius])
    cfg = _demo_config(cfg)
    station = AddHandStation(builder, cfg, meshcat=meshcat,
                             fixture=(size, X_WF) if cylinder else None)
    closed = np.array([b_cfg.spread, b_cfg.target, b_cfg.target, b_cfg.target])
    T = b_cfg.close_time
    ref, _ = AddJointReference(builder, "motor_reference",
                                 quintic_there_and_back(closed, T, T, 3 * T + 1.0))
    motor_in, tx, hook = AddBh8Transmission(builder, cfg, station)
    # The hand's own motor servo: a PD in motor angles (w = P q, bh8.motor_projection).
    to_motor = builder.AddNamedSystem("motor_state", MatrixGain(
        np.kron(np.eye(2), bh8.motor_projection())))
    builder.Connect(station.port("hand_state"), to_motor.get_input_port())
    pd = builder.AddNamedSystem("motor_pd", PidController(
        np.full(4, b_cfg.kp), np.zeros(4), np.full(4, b_cfg.kd)))
    builder.Connect(to_motor.get_output_port(), pd.get_input_port_estimated_state())
    builder.Connect(ref, pd.get_input_port_desired_state())
    servo = pd.get_output_port_control()
    limit = builder.AddNamedSystem("motor_limit", Saturation(
        np.full(4, -b_cfg.max_torque), np.full(4, b_cfg.max_torque)))
    builder.Connect(servo, limit.get_input_port())
    builder.Connect(limit.get_output_port(), motor_in)
    dt = cfg.plant.time_step
    logs = {"state": LogVectorOutput(station.port("hand_state"), builder, dt),
            "engaged": LogVectorOutput(tx.get_output_port_clutch_engaged(), builder, dt),
            "u": LogVectorOutput(limit.get_output_port(), builder, dt)}
    return builder.Build(), station, logs, hook


def _demo_config(cfg: Config) -> Config:
    """cfg with the demonstration's plant step, and a cylinder for its fixture."""
    c = copy.deepcopy(cfg)
    c.object.shape = "cylinder"
    c.plant.time_step = cfg.breakaway.time_step
    return c


def simulate_breakaway(cfg: Config, cylinder: bool = True, meshcat=None,
                       replay_path=None) -> BreakawayRun:
    """Close, hold, reopen (3 x breakaway.close_time s); logs and metrics."""
    diagram, station, logs, hook = build_breakaway_diagram(cfg, cylinder, meshcat)
    start_recording(meshcat)
    res = simulate(diagram, 3 * cfg.breakaway.close_time, station.plant, hooks=[hook],
                   config=cfg.simulator, label="breakaway")
    if replay_path is not None:
        write_replay(meshcat, replay_path)
    x = logs["state"].FindLog(res.context)
    t, q = x.sample_times().copy(), x.data().T[:, :8].copy()
    engaged = logs["engaged"].FindLog(res.context).data().T.copy()
    u = logs["u"].FindLog(res.context).data().T.copy()
    return BreakawayRun(t, q, engaged, u, RunStatus.of(res), breakaway_metrics(t, q, engaged))


def breakaway_metrics(t, q, engaged) -> dict:
    """Per finger: when its clutch first broke (s, nan if never), the proximal
    angle then (rad), how far the proximal moved while broken (rad), how far the
    distal closed while broken (rad), the largest |distal / proximal - 1/3|
    x 3 while engaged with the proximal past 0.1 rad (the coupling's relative
    error), and whether the clutch is engaged at the end."""
    out = {}
    for k, (finger, (p, d)) in enumerate(zip(("f1", "f2", "f3"), bh8.FLEX_JOINTS)):
        broken = engaged[:, k] < 0.5
        coupled = ~broken & (q[:, p] > 0.1)
        ratio = (np.max(np.abs(q[coupled, d] / q[coupled, p] / bh8.COUPLING - 1.0))
                 if coupled.any() else np.nan)
        first = int(np.argmax(broken)) if broken.any() else None
        out[finger] = {
            "breakaway_time_s": float(t[first]) if first is not None else np.nan,
            "breakaway_proximal_rad": float(q[first, p]) if first is not None else np.nan,
            "proximal_motion_broken_rad": float(np.ptp(q[broken, p])) if first else 0.0,
            "distal_closing_broken_rad": float(q[broken, d].max() - q[first, d])
            if first is not None else 0.0,
            "coupling_error": float(ratio), "engaged_at_end": bool(engaged[-1, k] > 0.5)}
    return out


def run_breakaway(cfg: Config, out: Path | str | None = None, meshcat=None) -> BreakawayRun:
    """The demonstration; writes metrics.json, breakaway_joint_angles.png, log.npz
    and, with a Meshcat, replay.html into ``out``. Raises ExperimentFailed (after
    writing) if the run stopped early."""
    from .. import plots
    replay = None if meshcat is None or out is None else Path(out) / "replay.html"
    run = simulate_breakaway(cfg, True, meshcat, replay)
    if out is None:
        return run
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_metrics(out, "breakaway", cfg, {"motor_pd": run.metrics},
                  {"status": {"motor_pd": "ok" if run.status.ok else run.status.message}})
    np.savez_compressed(out / "log.npz", t=run.t, q=run.q, engaged=run.engaged, u=run.u)
    plots.breakaway_figure(run, out)
    raise_if_failed({"motor_pd": run})
    return run

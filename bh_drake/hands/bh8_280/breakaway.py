"""The BH8-280's breakaway experiment: a power grasp that wraps a cylinder.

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
from matplotlib.figure import Figure
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.controllers import PidController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, Saturation

from ... import plots
from ...checks import positive
from ...config import Config, ConfigError
from ...diagrams import AddJointReference
from ...experiments.common import RunStatus, raise_if_failed, write_metrics
from ...report import format_table
from ...simulation import simulate
from ...station import AddHandStation
from ...trajectories import quintic_there_and_back
from ...visualization import start_recording, write_replay
from ...hand_interface.table import hand_of
from . import transmission as bh8
from .breakaway_config import BreakawayConfig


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
    reference -> the motor limit -> the station's actuation (its driver: the
    Bh8Transmission; at breakaway.time_step), with the cylinder welded across
    the palm (``cylinder`` False: free closing). Returns (diagram, station, logs)."""
    if "breakaway" not in hand_of(cfg).experiments:
        raise ConfigError("hand.model", cfg.hand.model,
                          "a hand with breakaway clutches (hand.model=bh8_280)")
    b_cfg: BreakawayConfig = cfg.breakaway   # the section its module registers
    builder = DiagramBuilder()
    size = (b_cfg.radius, b_cfg.length)
    X_WF = RigidTransform(RotationMatrix.MakeYRotation(np.pi / 2),
                          [0.0, 0.0, hand_of(cfg).palm_top + b_cfg.gap + b_cfg.radius])
    cfg = _demo_config(cfg)
    station = AddHandStation(builder, cfg, meshcat=meshcat,
                             fixture=(size, X_WF) if cylinder else None)
    closed = np.array([b_cfg.spread, b_cfg.target, b_cfg.target, b_cfg.target])
    T = b_cfg.close_time
    ref, _ = AddJointReference(builder, "motor_reference",
                                 quintic_there_and_back(closed, T, T, 3 * T + 1.0))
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
    builder.Connect(limit.get_output_port(), station.torque_input())
    dt = cfg.plant.time_step
    logs = {"state": LogVectorOutput(station.port("hand_state"), builder, dt),
            "engaged": LogVectorOutput(station.port("clutch_engaged"), builder, dt),
            "u": LogVectorOutput(limit.get_output_port(), builder, dt)}
    return builder.Build(), station, logs


def _demo_config(cfg: Config) -> Config:
    """cfg with the demonstration's plant step, and a cylinder for its fixture."""
    c = copy.deepcopy(cfg)
    c.object.shape = "cylinder"
    c.plant.time_step = cfg.breakaway.time_step
    return c


def simulate_breakaway(cfg: Config, cylinder: bool = True, meshcat=None,
                       replay_path=None) -> BreakawayRun:
    """Close, hold, reopen (3 x breakaway.close_time s); logs and metrics."""
    diagram, station, logs = build_breakaway_diagram(cfg, cylinder, meshcat)
    start_recording(meshcat)
    res = simulate(diagram, 3 * cfg.breakaway.close_time, station, config=cfg.simulator,
                   label="breakaway")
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


CLAIMS = {
    "breakaway_time_s": "(the proximal is stopped by the cylinder: the clutch breaks)",
    "breakaway_proximal_rad": "(where the proximal stopped)",
    "proximal_motion_broken_rad": "(0: the worm holds the proximal while broken)",
    "distal_closing_broken_rad": "(> 0: the distal keeps closing, wrapping the cylinder)",
    "coupling_error": "(distal / proximal vs 1/3 while engaged, relative)",
    "engaged_at_end": "(reopening past the breakaway resets the clutch)",
}


def print_breakaway_table(metrics: dict) -> None:
    """The breakaway demonstration: a column per finger. The paper has no
    breakaway: the last column is what the clutch design should show."""
    print(format_table(metrics, CLAIMS, "expected of the clutches"))


def check_breakaway(cfg: Config) -> None:
    """ConfigError naming the breakaway.* key out of its range."""
    b = cfg.breakaway
    for name in ("radius", "length", "target", "close_time", "max_torque", "kp", "time_step"):
        positive(f"breakaway.{name}", getattr(b, name))
    for name in ("gap", "spread", "kd"):
        positive(f"breakaway.{name}", getattr(b, name), True)


def run_breakaway(cfg: Config, out: Path | str | None = None, meshcat=None) -> BreakawayRun:
    """The demonstration; writes metrics.json, breakaway_joint_angles.png, log.npz
    and, with a Meshcat, replay.html into ``out``. Raises ExperimentFailed (after
    writing) if the run stopped early."""
    replay = None if meshcat is None or out is None else Path(out) / "replay.html"
    run = simulate_breakaway(cfg, True, meshcat, replay)
    if out is None:
        return run
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_metrics(out, "breakaway", cfg, {"motor_pd": run.metrics},
                  {"status": {"motor_pd": "ok" if run.status.ok else run.status.message}})
    np.savez_compressed(out / "log.npz", t=run.t, q=run.q, engaged=run.engaged, u=run.u)
    breakaway_figure(run, out)
    raise_if_failed({"motor_pd": run})
    return run


def breakaway_figure(run, out: Path) -> Path:
    """The BH8-280's breakaway: each finger's distal against its proximal joint
    angle (rad) beside the 1/3 coupling line, its breakaway instants marked;
    below, the clutches' state against time."""
    COUPLING, FLEX_JOINTS = bh8.COUPLING, bh8.FLEX_JOINTS
    fig = Figure(figsize=(7, 7))
    top, bottom = fig.subplots(2, 1, gridspec_kw={"height_ratios": [3, 1]})
    colors = ("tab:red", "tab:green", "tab:blue")
    q_p_max = max(run.q[:, p].max() for p, _ in FLEX_JOINTS)
    # The coupling line wide and pale under the fingers (which coincide here: the
    # grasp is symmetric), each finger in its own dash pattern.
    top.plot([0, q_p_max], [0, COUPLING * q_p_max], color="0.75", lw=6,
             label="distal = proximal / 3")
    for k, ((p, d), color, ls) in enumerate(zip(FLEX_JOINTS, colors, ("-", "--", ":"))):
        top.plot(run.q[:, p], run.q[:, d], color=color, lw=1.5, ls=ls, label=f"F{k + 1}")
        breaks = np.nonzero(np.diff(run.engaged[:, k]) < 0)[0] + 1
        top.plot(run.q[breaks, p], run.q[breaks, d], "o", color=color, mfc="none", ms=9,
                 label=f"F{k + 1} breakaway" if breaks.size else None)
        bottom.step(run.t, run.engaged[:, k] + 0.04 * k, where="post", color=color,
                    label=f"F{k + 1}")
    top.set_xlabel("proximal joint angle (rad)")
    top.set_ylabel("distal joint angle (rad)")
    top.set_title("BH8-280 closing on a cylinder: breakaway and reset")
    top.grid(alpha=0.3)
    top.legend(fontsize=8, loc="upper left")
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("clutch engaged (1) / broken (0)")
    bottom.set_yticks([0, 1])
    bottom.grid(alpha=0.3)
    return plots.save(fig, Path(out) / "breakaway_joint_angles.png")

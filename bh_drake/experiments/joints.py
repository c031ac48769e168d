"""Free-space joint tracking, HOSM vs SMC vs CTC (the paper's Figs 3-5)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..diagrams import build_joint_tracking_diagram
from ..scenario import Scenario
from ..sampled_station import loop_adder, loop_label
from ..metrics import joint_metrics, torque_metrics
from ..simulation import simulate
from ..station import effort_limits
from ..visualization import start_recording, write_replay
from .common import (
    RunStatus,
    copy_first_replay,
    raise_if_failed,
    replay_path,
    run_status,
    save_logs,
    write_metrics,
)


@dataclass
class JointRun:
    """One joint-tracking run: logs every plant step (s, rad, rad/s, N m)."""
    controller: str
    t: np.ndarray
    q: np.ndarray              # (N, nq)
    v: np.ndarray              # (N, nq)
    q_desired: np.ndarray      # (N, nq), the reference tracked
    tau: np.ndarray            # (N, nq), what the actuators applied (no disturbance)
    q_target: np.ndarray       # (nq,)
    status: RunStatus
    metrics: dict


def simulate_joint_controller(scenario: Scenario | Config, controller: str | None,
                              meshcat=None, replay_path=None) -> JointRun:
    """One run from rest at the hand's home posture (q = 0 within its limits;
    ``controller=None``: zero torque), in cfg.loop's control loop. With a
    Meshcat the run is shown live, recorded, and written to ``replay_path``."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    jd = build_joint_tracking_diagram(sc, controller, meshcat=meshcat,
                                      add_station=loop_adder(sc))
    start_recording(meshcat)
    res = simulate(jd.diagram, cfg.duration, jd.station, config=cfg.simulator,
                   label=f"joints {controller}{loop_label(cfg)}")
    if replay_path is not None:
        write_replay(meshcat, replay_path)
    n = jd.station.plant.num_velocities()
    state = jd.loggers["state"].FindLog(res.context)
    x = state.data().T
    t = state.sample_times().copy()
    q_des = jd.loggers["desired_state"].FindLog(res.context).data().T[:, :n].copy()
    tau = (jd.loggers["torque"].FindLog(res.context).data().T.copy() if "torque" in jd.loggers
           else np.zeros((t.size, n)))
    q = x[:, :n].copy()
    metrics = joint_metrics(t, q, jd.q_target, q_des, tau) if t.size >= 2 else {}
    metrics.update(torque_metrics(tau, effort_limits(jd.station.plant, jd.station.hand)))
    return JointRun(controller, t, q, x[:, n:].copy(), q_des, tau, jd.q_target,
                    RunStatus.of(res), metrics)


def run_joints(scenario: Scenario | Config, out: Path | str | None = None, meshcat=None,
               runs: dict | None = None) -> dict:
    """Runs every controller of ``cfg.joints.controllers`` and writes, into ``out``:
    metrics.json, fig3_*.png and fig4_*.png (every run's joints), fig5_*.png
    (every run's F3 torques; the paper's SMC and HOSM, one not run is said in it)
    and log.npz. Returns {name: JointRun}.

    With a Meshcat, each run is shown and written to ``replay_<name>.html``
    (``replay.html``: the first controller's).
    Raises ExperimentFailed (after writing what it has) if a run diverged.
    ``runs`` ({name: JointRun}, e.g. simulated elsewhere) are written instead
    of simulating. ``joints.studies`` are not run here but by
    bh_drake.sweep.joint_studies.run_with_studies (they run on the sweep engine, which reads
    the experiment table, which holds this function).
    """
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    names = cfg.joints.controllers
    runs = runs or {name: simulate_joint_controller(sc, name, meshcat,
                                                    replay_path(out, meshcat, name))
                    for name in names}
    copy_first_replay(out, meshcat, names)
    if out is None:
        return runs
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_metrics(out, "joints", cfg, {k: r.metrics for k, r in runs.items()},
                  {"status": run_status(runs)})
    q_target = next(iter(runs.values())).q_target
    save_logs(out, runs, ("t", "q", "v", "q_desired", "tau"), q_target=q_target)
    panels = sc.hand.figure_joints()
    plots.fig3(runs, q_target, out, panels)
    plots.fig4(runs, q_target, out, panels)
    plots.fig5(runs, out, panels)
    raise_if_failed(runs)
    return runs

"""The one-diagram pipeline: approach -> grasp -> manipulate with HOSM + AFIM."""
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..scenario import Scenario
from ..metrics import joint_metrics, torque_metrics
from ..trajectories import quintic_through
from .common import ExperimentFailed, write_metrics
from .manipulate import ManipulationRun, simulate_manipulation


def pipeline_metrics(run: ManipulationRun, scenario: Scenario | Config) -> dict:
    """Per phase: the approach's joint tracking (to the pre-grasp pose) and its
    torques, the grasp phase's force metrics, the manipulate phase's tracking metrics."""
    sc = Scenario.of(scenario)
    cfg, g, hand = sc.cfg, run.grasp, sc.hand
    approach = g.t < g.setup.t_grasp
    q = g.hand_state[approach, :hand.num_joints()]
    plan = g.setup.plan
    # From the hand's home posture, where the approach starts (the plant's default).
    traj = quintic_through(plan.approach(hand.home_positions()), cfg.grasp.approach_time,
                           g.setup.t_grasp)
    q_des = np.array([traj.value(ti).ravel() for ti in g.t[approach]])
    metrics = joint_metrics(g.t[approach], q, plan.q_pregrasp, q_des, g.torque[approach])
    metrics.update(torque_metrics(g.torque[approach], g.effort_limits))
    return {"approach": metrics, "grasp": g.metrics, "manipulate": run.metrics}


def write_pipeline(run: ManipulationRun, scenario: Scenario | Config, out: Path) -> dict:
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    phases = pipeline_metrics(run, sc)
    g = run.grasp
    write_metrics(out, "pipeline", cfg, {"hosm+afim": phases},
                  {"status": "ok" if g.status.ok else g.status.message,
                   "phase_start_s": {"approach": 0.0, "grasp": g.setup.t_grasp,
                                     "manipulate": g.setup.t_manip}})
    keys = ("t", "phase", "hand_state", "object_state", "normal_forces", "torque",
            "desired_motion", "regulated_position", "desired_position")
    np.savez_compressed(out / "log.npz", **{k: getattr(g, k) for k in keys})
    plots.pipeline_overview(g, out, sc.hand.joint_names())
    return phases


def run_pipeline(scenario: Scenario | Config, out: Path | str, meshcat=None,
                 run: ManipulationRun | None = None) -> dict:
    """Simulates the pipeline (or takes ``run``, the manipulate experiment's
    HOSM run, which is this very diagram) and writes DIR/metrics.json,
    pipeline_overview.png, log.npz (and replay.html with a Meshcat)."""
    sc = Scenario.of(scenario)
    out = Path(out)
    if run is None:
        replay = out / "replay.html" if meshcat is not None else None
        run = simulate_manipulation(sc, "hosm", meshcat, replay)
    phases = write_pipeline(run, sc, out)
    if not run.status.ok:
        raise ExperimentFailed(run.status.message)
    return phases

"""The one-diagram pipeline: approach -> grasp -> manipulate with HOSM + AFIM."""
import json
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..metrics import joint_metrics
from ..trajectories import quintic_rise
from .common import ExperimentFailed, write_metrics
from .manipulate import simulate_manipulation


def pipeline_metrics(run, cfg: Config) -> dict:
    """Per phase: the approach's joint tracking (to the pre-grasp pose), the
    grasp phase's force metrics, the manipulate phase's tracking metrics."""
    t = run["t"]
    approach = t < run["t_grasp"]
    q = run["hand_state"][approach, :8]
    plan = run["plan"]
    traj = quintic_rise(np.zeros(8), plan.q_pregrasp, cfg.grasp.approach_time, run["t_grasp"])
    q_des = np.array([traj.value(ti).ravel() for ti in t[approach]])
    return {"approach": joint_metrics(t[approach], q, plan.q_pregrasp, q_des,
                                      run["torque"][approach]),
            "grasp": run["grasp_metrics"], "manipulate": run["metrics"]}


def write_pipeline(run, cfg: Config, out: Path) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    phases = pipeline_metrics(run, cfg)
    write_metrics(out, "pipeline", cfg, {"hosm+afim": phases},
                  {"status": "ok" if run["ok"] else run["message"],
                   "phase_start_s": {"approach": 0.0, "grasp": run["t_grasp"],
                                     "manipulate": run["t_manip"]}})
    keys = ("t", "phase", "hand_state", "object_state", "normal_forces", "torque",
            "desired_motion", "regulated_position", "desired_position")
    np.savez_compressed(out / "log.npz", **{k: run[k] for k in keys})
    plots.pipeline_overview(run, cfg.grasp.desired_force, out)
    return phases


def run_pipeline(cfg: Config, out: Path | str, meshcat=None, run=None) -> dict:
    """Simulates the pipeline (or takes ``run``, the manipulate experiment's
    HOSM run, which is this very diagram) and writes DIR/metrics.json,
    pipeline_overview.png, log.npz (and replay.html with a Meshcat)."""
    out = Path(out)
    if run is None:
        replay = out / "replay.html" if meshcat is not None else None
        run = simulate_manipulation(cfg, "hosm", meshcat, replay)
    phases = write_pipeline(run, cfg, out)
    if not run["ok"]:
        raise ExperimentFailed(run["message"])
    return phases

"""Free-space joint tracking, HOSM vs SMC vs CTC (the paper's Figs 3-5)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..diagrams import build_joint_tracking_diagram
from ..metrics import joint_metrics
from ..simulation import simulate
from ..visualization import start_recording, write_replay
from .common import _copy_first_replay, _replay, raise_if_failed, run_status, write_metrics


def simulate_joint_controller(cfg: Config, controller: str | None, meshcat=None,
                              replay_path=None) -> dict:
    """One run from rest at q = 0 (``controller=None``: zero torque).

    Returns the logs (t, q, v, q_desired, tau), the metrics and the run status.
    With a Meshcat the run is shown live, recorded, and written to ``replay_path``.
    """
    jd = build_joint_tracking_diagram(cfg, controller, meshcat=meshcat)
    start_recording(meshcat)
    res = simulate(jd.diagram, cfg.duration, jd.handles.plant)
    if replay_path is not None:
        write_replay(meshcat, replay_path)
    ctx = res.context
    n = jd.handles.plant.num_velocities()
    state = jd.loggers["state"].FindLog(ctx)
    des = jd.loggers["desired_state"].FindLog(ctx)
    x = state.data().T
    run = {"t": state.sample_times().copy(), "q": x[:, :n].copy(), "v": x[:, n:].copy(),
           "q_desired": des.data().T[:, :n].copy(), "ok": res.ok, "message": res.message,
           "t_end": res.t_end, "wall_time": res.wall_time, "q_target": jd.q_target}
    if "torque" in jd.loggers:
        run["tau"] = jd.loggers["torque"].FindLog(ctx).data().T.copy()
    else:
        run["tau"] = np.zeros_like(run["q"])
    if len(run["t"]) >= 2:
        run["metrics"] = joint_metrics(run["t"], run["q"], jd.q_target, run["q_desired"],
                                       run["tau"])
    else:
        run["metrics"] = {}
    return run


def run_joints(cfg: Config, out: Path | str | None = None, meshcat=None) -> dict:
    """Runs every controller of ``cfg.joints.controllers`` and writes, into ``out``:
    metrics.json, fig3_*.png and fig4_*.png (HOSM vs CTC), fig5_*.png (SMC vs
    HOSM torques of F3, when both ran) and log.npz. Returns {name: run}.

    With a Meshcat, each run is shown and written to ``replay_<name>.html``
    (``replay.html``: the first controller's).
    Raises ExperimentFailed (after writing what it has) if a run diverged.
    """
    runs = {name: simulate_joint_controller(cfg, name, meshcat, _replay(out, meshcat, name))
            for name in cfg.joints.controllers}
    _copy_first_replay(out, meshcat, cfg.joints.controllers)
    if out is None:
        return runs
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_metrics(out, "joints", cfg, {k: r["metrics"] for k, r in runs.items()},
                  {"status": run_status(runs)})
    logs = {}
    for k, r in runs.items():
        for key in ("t", "q", "v", "q_desired", "tau"):
            logs[f"{k}_{key}"] = r[key]
    np.savez_compressed(out / "log.npz", q_target=next(iter(runs.values()))["q_target"],
                        **logs)
    q_target = next(iter(runs.values()))["q_target"]
    pair = {k: runs[k] for k in ("hosm", "ctc") if k in runs} or runs
    plots.fig3(pair, q_target, out)
    plots.fig4(pair, q_target, out)
    if "smc" in runs and "hosm" in runs:
        plots.fig5(runs, out)
    raise_if_failed(runs)
    return runs

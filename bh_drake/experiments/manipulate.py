"""Object manipulation with object-space HOSM vs CTC (the paper's Figs 6-7)."""
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..metrics import manipulation_metrics, object_tracking_errors
from .common import _copy_first_replay, _replay, raise_if_failed, run_status, write_metrics
from .grasp import simulate_grasp


def simulate_manipulation(cfg: Config, controller: str, meshcat=None, replay_path=None):
    """Approach -> grasp (AFIM) -> manipulate with ``controller`` ('hosm' or 'ctc').

    The run's ``metrics`` are the manipulation metrics; ``grasp_metrics`` are
    the grasp phase's."""
    run = simulate_grasp(cfg, "afim", meshcat, replay_path, manipulation=controller)
    run["grasp_metrics"] = run["metrics"]
    t = run["t"]
    t_m, e_p, e_R = object_tracking_errors(t, run["object_state"], run["desired_motion"],
                                           run["t_manip"])
    k = t >= run["t_manip"] - 1e-9
    run.update(manip_t=t_m, e_p=e_p, e_R=e_R)
    run["metrics"] = manipulation_metrics(
        t_m, e_p, e_R, run["normal_forces"][k], run["tangential_forces"][k],
        cfg.object.friction, cfg.grasp.desired_force, run["dropped"])
    return run


def run_manipulate(cfg: Config, out: Path | str | None = None, meshcat=None) -> dict:
    """Each of ``cfg.manipulation.controllers``; writes metrics.json,
    fig6_object_position_error.png, fig7_object_orientation_error.png, log.npz."""
    names = cfg.manipulation.controllers
    runs = {n: simulate_manipulation(cfg, n, meshcat, _replay(out, meshcat, n)) for n in names}
    _copy_first_replay(out, meshcat, names)
    if out is None:
        return runs
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    any_run = next(iter(runs.values()))
    extra = {"status": run_status(runs),
             "grasp_phase": {k: r["grasp_metrics"] for k, r in runs.items()},
             "t_manipulate_s": any_run["t_manip"]}
    write_metrics(out, "manipulate", cfg, {k: r["metrics"] for k, r in runs.items()}, extra)
    keys = ("t", "normal_forces", "contact_forces", "hand_state", "object_state", "torque",
            "phase", "desired_motion", "manip_t", "e_p", "e_R")
    np.savez_compressed(out / "log.npz", t_manip=any_run["t_manip"],
                        **{f"{k}_{key}": r[key] for k, r in runs.items() for key in keys})
    plots.fig6(runs, out)
    plots.fig7(runs, out)
    raise_if_failed(runs)
    return runs

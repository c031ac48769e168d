"""One run of one experiment from plain data: what a sweep's worker executes.

``run_sample(experiment, config, controller)`` takes the config as plain data
(``bh_drake.config.to_dict``), builds its own diagram and returns the run's
metrics with its status; nothing in or out needs pickling beyond dicts.
"""
from __future__ import annotations

EXPERIMENTS = ("joints", "grasp", "manipulate")

# The metrics each experiment's run reports (metrics.json's per-controller keys).
METRICS = {
    "joints": ("settling_time_s", "overshoot_rad", "final_error_rad", "rms_error_rad",
               "torque_tv", "peak_torque_nm", "saturated_fraction"),
    "grasp": ("force_ss_error_n", "force_overshoot_n", "force_rise_time_s", "object_dropped",
              "min_friction_margin_n", "object_drift_mm", "support_removed_drift_mm",
              "peak_torque_nm", "saturated_fraction"),
    "manipulate": ("pos_rms_mm", "pos_final_mm", "ori_rms_rad", "ori_final_rad",
                   "object_dropped", "min_friction_margin_n", "force_ss_error_n",
                   "peak_torque_nm", "saturated_fraction"),
}
# The registry space of each experiment's controllers.
SPACE = {"joints": "joint", "grasp": "grasp", "manipulate": "object"}


def controllers_key(experiment: str) -> str:
    return {"joints": "joints.controllers", "grasp": "grasp.controllers",
            "manipulate": "manipulation.controllers"}[experiment]


def run_sample(experiment: str, config: dict, controller: str, meshcat=None,
               out=None) -> dict:
    """{"ok", "message", "wall_s", **metrics} of one run of ``controller`` in
    ``experiment`` with ``config`` (plain data, checked here). With ``out`` the
    experiment's figures and metrics.json for this one controller go there too."""
    from ..config import from_dict
    from ..validation import validate
    cfg = from_dict(config)
    validate(cfg)
    if out is not None:
        return _run_into(experiment, cfg, controller, meshcat, out)
    run = _simulate(experiment, cfg, controller, meshcat)
    return {"ok": run.status.ok, "message": run.status.message,
            "wall_s": run.status.wall_time, **run.metrics}


def simulate_plain_group(experiment: str, config: dict, controllers: list) -> dict:
    """{controller: typed run} of several controllers of one experiment, from
    plain config data (each a plain dataclass of numpy arrays, picklable),
    equal to each one's own run: the manipulate experiment's share their
    part before the hand-over (manipulate.simulate_manipulations)."""
    from ..config import from_dict
    from ..simulation import set_quiet
    set_quiet(True)
    cfg = from_dict(config)
    if experiment == "manipulate":
        from .manipulate import simulate_manipulations
        return simulate_manipulations(cfg, controllers)
    return {c: _simulate(experiment, cfg, c, None) for c in controllers}


def _simulate(experiment, cfg, controller, meshcat):
    if experiment == "joints":
        from .joints import simulate_joint_controller
        return simulate_joint_controller(cfg, controller, meshcat)
    if experiment == "grasp":
        from .grasp import simulate_grasp
        return simulate_grasp(cfg, controller, meshcat)
    from .manipulate import simulate_manipulation
    return simulate_manipulation(cfg, controller, meshcat)


def _run_into(experiment, cfg, controller, meshcat, out) -> dict:
    """The experiment's own run_* for this one controller, writing into ``out``."""
    import copy
    from .common import ExperimentFailed
    cfg = copy.deepcopy(cfg)
    section, field = controllers_key(experiment).split(".")
    setattr(getattr(cfg, section), field, [controller])
    from .grasp import run_grasp
    from .joints import run_joints
    from .manipulate import run_manipulate
    run = {"joints": run_joints, "grasp": run_grasp, "manipulate": run_manipulate}[experiment]
    try:
        runs = run(cfg, out, meshcat)
    except ExperimentFailed:          # the run stopped early; its outputs are written
        import json
        from pathlib import Path
        doc = json.loads((Path(out) / "metrics.json").read_text())
        return {"ok": False, "message": doc["status"][controller],
                **doc["controllers"][controller]}
    r = runs[controller]
    return {"ok": r.status.ok, "message": r.status.message, "wall_s": r.status.wall_time,
            **r.metrics}

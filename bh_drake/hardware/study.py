"""``bh-drake loop-study``: the grasp and joints experiments under a fixed
control period and a fixed delay (cfg.loop: sampled_station.AddSampledStation), over a grid,
in one process; the robustness map of AFIM and HOSM beside the baselines."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..experiments.grasp import simulate_grasp
from ..experiments.joints import simulate_joint_controller
from ..load import load_config
from ..metrics import finger_force_errors


def with_loop(cfg: Config, period: float, delay: float) -> Config:
    """``cfg`` with cfg.loop set to ``period`` s and ``delay`` s."""
    cfg = copy.deepcopy(cfg)
    cfg.loop.period, cfg.loop.delay = float(period), float(delay)
    return cfg


def simulate_loop_grasp(cfg: Config, law: str, period: float, delay: float):
    """The grasp experiment's run of ``law`` in a loop of ``period`` s and
    ``delay`` s (a GraspRun: its metrics from the station's own ports)."""
    return simulate_grasp(with_loop(cfg, period, delay), law)


def simulate_loop_joints(cfg: Config, controller: str, period: float, delay: float) -> dict:
    """The joints experiment's run of ``controller`` in that loop: (ok, its metrics)."""
    run = simulate_joint_controller(with_loop(cfg, period, delay), controller)
    return run.status.ok, run.metrics


GRASP_LAWS = ("afim", "imc")
JOINT_LAWS = ("hosm", "smc", "ctc")
FORCE_TOLERANCE = 0.05       # of F_d: the grip holds its target
JOINT_TOLERANCE = 0.01       # rad: the joints reach their targets


def grasp_cell(cfg: Config, law: str, period: float, delay: float) -> dict:
    """One grasp run's row: its metrics, the force error as a share of each
    finger's target, and whether the claim holds (held, within FORCE_TOLERANCE)."""
    run = simulate_loop_grasp(cfg, law, period, delay)
    m = run.metrics
    rel = float(np.max(finger_force_errors(run.t[run.t < run.force_window_end],
                                           run.normal_forces[run.t < run.force_window_end],
                                           run.setup.force_targets, run.setup.t_grasp)
                       / run.setup.force_targets)) if run.t.size > 10 else float("nan")
    holds = bool(run.status.ok and not m.get("object_dropped") and rel <= FORCE_TOLERANCE)
    return {"experiment": "grasp", "controller": law, "period_ms": period * 1e3,
            "delay_ms": delay * 1e3, "ok": run.status.ok, "message": run.status.message,
            "holds": holds, "force_ss_error_rel": rel,
            **{k: m.get(k) for k in ("force_ss_error_n", "force_overshoot_n", "object_dropped",
                                     "support_removed_drift_mm")}}


def joints_cell(cfg: Config, controller: str, period: float, delay: float) -> dict:
    ok, m = simulate_loop_joints(cfg, controller, period, delay)
    holds = bool(ok and m.get("final_error_rad", np.inf) <= JOINT_TOLERANCE)
    return {"experiment": "joints", "controller": controller, "period_ms": period * 1e3,
            "delay_ms": delay * 1e3, "ok": ok, "holds": holds,
            **{k: m.get(k) for k in ("final_error_rad", "rms_error_rad", "overshoot_rad",
                                     "torque_tv")}}


def breaks_at(rows, experiment: str, controller: str) -> list:
    """The grid's cells where the claim fails: [(period ms, delay ms)], sorted."""
    return sorted((r["period_ms"], r["delay_ms"]) for r in rows
                  if r["experiment"] == experiment and r["controller"] == controller
                  and not r["holds"])


def run_study(cfg: Config, periods, delays, out, retuned: str | None = None) -> dict:
    """Every grasp law and joint controller at each (period, delay), on ``cfg``
    and on the ``retuned`` preset (the baselines too: its F_d and impedance
    filter are theirs as well); writes DIR/loop_study.json and
    DIR/loop_study.png, returns the document."""
    configs = {cfg.preset: cfg}
    if retuned and retuned != cfg.preset:
        configs[retuned] = load_config(retuned)
    rows = []
    for name, c in configs.items():
        for period in periods:
            for delay in delays:
                rows += [{"config": name, **grasp_cell(c, law, period, delay)}
                         for law in GRASP_LAWS]
                rows += [{"config": name, **joints_cell(c, j, period, delay)}
                         for j in JOINT_LAWS]
    doc = {"periods_ms": [p * 1e3 for p in periods], "delays_ms": [d * 1e3 for d in delays],
           "force_tolerance": FORCE_TOLERANCE, "joint_tolerance_rad": JOINT_TOLERANCE,
           "configs": list(configs), "rows": rows,
           "contact_models": {name: c.plant.contact_model for name, c in configs.items()}}
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "loop_study.json").write_text(json.dumps(doc, indent=1, default=float) + "\n")
    plots.loop_study_figure(doc, out / "loop_study.png")
    return doc

"""Studies of the joint experiment: the robustness envelope over model error x
disturbance frequency, and each law's final error against its chattering over
a range of robust-term gains (``joints.studies``: envelope, gains).

Each point is one joint run from a plain list of ``--set`` overrides, so the
points run at once on the local Dask cluster (bh_drake.parallel.run_tasks)
and reproduce one by one.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config, to_dict
from ..parallel import run_tasks

ENVELOPE_MASS_SCALES = (0.5, 0.7, 1.0, 1.5, 2.0)
ENVELOPE_FREQUENCIES = (0.5, 2.0, 5.0, 7.5, 10.0)      # Hz
ENVELOPE_CONTROLLERS = ("hosm", "hosm_fixed", "smc", "ctc")
GAIN_ALPHAS = tuple(float(a) for a in np.geomspace(100.0, 30000.0, 8))   # rad/s^2
GAIN_LAWS = ("smc", "hosm_fixed", "hosm_qc")
TV_BUDGET = 1e3        # N m/s, the chattering budget of the gain study
ERROR_TARGET = 1e-3    # rad, the envelope's final-error target
TV_SHARE = 0.05        # the envelope's torque-TV limit, as a share of SMC's


POINT = "bh_drake.experiments.joint_studies:point"


def point(base: dict, overrides: list, controller: str) -> dict:
    """One joint run (a worker's task): its metrics."""
    from ..config import from_dict, load_config
    from ..simulation import set_quiet
    from .joints import simulate_joint_controller
    set_quiet(True)
    cfg = load_config(overrides=overrides, check=False, base=from_dict(base))
    run = simulate_joint_controller(cfg, controller)
    return {"ok": run.status.ok, "message": run.status.message, **run.metrics}


def envelope(cfg: Config, workers: int | None = None,
             controllers=ENVELOPE_CONTROLLERS) -> dict:
    """Every controller (hosm and smc among them) at every (mass_scale, frequency)."""
    base = to_dict(cfg)
    tasks = [(base, [f"uncertainty.mass_scale={m}", f"disturbance.frequency={f}"], c)
             for m in ENVELOPE_MASS_SCALES for f in ENVELOPE_FREQUENCIES
             for c in controllers]
    results = run_tasks(POINT, tasks, workers)
    grid = {c: np.full((len(ENVELOPE_MASS_SCALES), len(ENVELOPE_FREQUENCIES)), np.nan)
            for c in controllers}
    tv = {c: grid[c].copy() for c in controllers}
    for (_, overrides, c), r in zip(tasks, results):
        i = ENVELOPE_MASS_SCALES.index(float(overrides[0].split("=")[1]))
        j = ENVELOPE_FREQUENCIES.index(float(overrides[1].split("=")[1]))
        grid[c][i, j], tv[c][i, j] = r["final_error_rad"], r["torque_tv"]
    hosm_ok = (grid["hosm"] < ERROR_TARGET) & (tv["hosm"] <= TV_SHARE * tv["smc"])
    return {"mass_scales": list(ENVELOPE_MASS_SCALES),
            "frequencies_hz": list(ENVELOPE_FREQUENCIES),
            "amplitude_nm": cfg.disturbance.amplitude,
            "final_error_rad": {c: g.tolist() for c, g in grid.items()},
            "torque_tv": {c: g.tolist() for c, g in tv.items()},
            "hosm_meets_targets": hosm_ok.tolist(),
            "targets": {"final_error_rad": ERROR_TARGET, "tv_share_of_smc": TV_SHARE}}


def gain_study(cfg: Config, workers: int | None = None) -> dict:
    """Final error and torque TV of each law of GAIN_LAWS at each alpha of
    GAIN_ALPHAS, and each law's best final error within TV_BUDGET."""
    base = to_dict(cfg)
    tasks = [(base, [f"joint_hosm.alpha={a}"], law) for law in GAIN_LAWS for a in GAIN_ALPHAS]
    results = run_tasks(POINT, tasks, workers)
    rows = {law: [] for law in GAIN_LAWS}
    for (_, overrides, law), r in zip(tasks, results):
        rows[law].append({"alpha": float(overrides[0].split("=")[1]),
                          "final_error_rad": r["final_error_rad"], "torque_tv": r["torque_tv"]})
    best = {}
    for law, points in rows.items():
        within = [p for p in points if p["torque_tv"] <= TV_BUDGET]
        best[law] = min(within, key=lambda p: p["final_error_rad"]) if within else None
    return {"alphas": list(GAIN_ALPHAS), "laws": rows, "tv_budget": TV_BUDGET,
            "best_within_budget": best}


def run_studies(cfg: Config, out: Path, studies, workers: int | None = None) -> dict:
    """Runs each of ``studies`` (envelope, gains) into ``out``: JSON and figures."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    if "envelope" in studies:
        done["envelope"] = envelope(cfg, workers)
        (out / "envelope.json").write_text(json.dumps(done["envelope"], indent=2) + "\n")
        plots.envelope_heatmaps(done["envelope"], out)
    if "gains" in studies:
        done["gains"] = gain_study(cfg, workers)
        (out / "gain_study.json").write_text(json.dumps(done["gains"], indent=2) + "\n")
        plots.gain_study(done["gains"], out)
    return done

"""Studies of the joint experiment (``joints.studies``): the robustness envelope
over model error x disturbance frequency (``envelope``), and each law's final
error against its chattering over a range of robust-term gains (``gains``).

Each study is a sweep of the shipped ``sweeps/`` (bh_drake.sweeps: joints_envelope.yaml,
gain_pareto.yaml): their grids, controllers and success bound, one run per
grid cell on the study's own config (the specs' random draws are left out, so
the cells are the config's points), run by the sweep engine into
DIR/<study>/ (a sweep folder: rows, summary, figures, ``sweep-replay``). The
study's JSON and figure are made from those rows.

This module is the sweep engine's (which reads the experiment table), so the
joints experiment cannot call it: whoever runs an experiment for a user
(the CLI, ``bh-drake run``) calls ``run_with_studies``.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import yaml

from .. import plots
from ..config import JOINT_STUDY_SPECS, Config, ConfigError, to_dict
from ..load import load_config
from ..resources import sweep_spec
from ..scenario import Scenario
from ..experiments.common import ExperimentFailed
from ..experiments.table import Experiment
from .results import load_results
from .run import SweepOptions, run_sweep
from .spec import parse_spec

TV_BUDGET = 1e3        # N m/s, the chattering budget of the gain study
TV_SHARE = 0.05        # the envelope's torque-TV limit, as a share of SMC's
# Config keys a study's base never sets: the config's own name, the
# controller list (the spec's controllers) and the studies themselves.
NOT_IN_BASE = ("preset", "joints.controllers", "joints.studies")


def _leaves(doc: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in doc.items():
        if isinstance(value, dict):
            out.update(_leaves(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def study_spec(study: str, cfg: Config, controllers=None):
    """The Spec of ``study``: its sweep's grid, controllers (or ``controllers``)
    and success bound, one sample per cell, with the config keys where
    ``cfg`` differs from the defaults as its base."""
    path = sweep_spec(JOINT_STUDY_SPECS[study])
    if not path.is_file():
        raise ConfigError("joints.studies", study,
                          f"a study whose sweep spec {JOINT_STUDY_SPECS[study]} ships in "
                          "sweeps/ (bh_drake.sweeps)")
    data = yaml.safe_load(path.read_text())
    grid = {k: d for k, d in data["parameters"].items() if "grid" in d}
    defaults = _leaves(to_dict(load_config()))
    base = {k: v for k, v in _leaves(to_dict(cfg)).items()
            if k not in NOT_IN_BASE and k not in grid and v != defaults.get(k)}
    data.update(parameters=grid, samples=1, base=base,
                controllers=list(controllers or data["controllers"]))
    return parse_spec(data, str(path))


def run_study(study: str, cfg: Config, out: Path, workers: int | None = None,
              controllers=None):
    """Runs ``study``'s sweep afresh into ``out``: (its Spec, its rows)."""
    spec = study_spec(study, cfg, controllers)
    shutil.rmtree(out, ignore_errors=True)
    run_sweep(spec, out, SweepOptions(workers=workers, quiet=True))
    rows = load_results(out)
    failed = rows[rows["status"] != "ok"]
    if len(failed) or len(rows) != len(spec.controllers) * _cells(spec):
        why = failed["message"].iloc[0] if len(failed) else "runs got no result"
        raise ExperimentFailed(f"{study} study: {len(failed)} of {len(rows)} runs failed "
                               f"({why}); its rows are in {out}")
    return spec, rows


def _cells(spec) -> int:
    return int(np.prod([len(p.values) for p in spec.grid]))


def _cell(rows, controller: str, where: dict, metric: str) -> float:
    """``metric`` of ``controller``'s run at grid point ``where`` (key -> value)."""
    mask = rows["controller"] == controller
    for key, value in where.items():
        mask &= rows[key] == value
    return float(rows[mask][metric].iloc[0])


def envelope(cfg: Config, out: Path, workers: int | None = None, controllers=None) -> dict:
    """Every controller of the envelope at every (mass_scale, frequency) of
    sweeps/joints_envelope.yaml, at ``cfg``'s disturbance amplitude."""
    spec, rows = run_study("envelope", cfg, Path(out) / "envelope", workers, controllers)
    ms, fs = (p.values for p in spec.grid)
    grid = {c: np.array([[_cell(rows, c, {spec.grid[0].key: m, spec.grid[1].key: f},
                                "final_error_rad") for f in fs] for m in ms])
            for c in spec.controllers}
    tv = {c: np.array([[_cell(rows, c, {spec.grid[0].key: m, spec.grid[1].key: f},
                              "torque_tv") for f in fs] for m in ms])
          for c in spec.controllers}
    target = spec.success["final_error_rad"]["max"]
    hosm_ok = None       # without both HOSM and SMC there is no share to meet
    if {"hosm", "smc"} <= set(grid):
        hosm_ok = ((grid["hosm"] < target) & (tv["hosm"] <= TV_SHARE * tv["smc"])).tolist()
    return {"mass_scales": list(ms), "frequencies_hz": list(fs),
            "amplitude_nm": cfg.disturbance.amplitude,
            "final_error_rad": {c: g.tolist() for c, g in grid.items()},
            "torque_tv": {c: g.tolist() for c, g in tv.items()},
            "hosm_meets_targets": hosm_ok,
            "targets": {"final_error_rad": target, "tv_share_of_smc": TV_SHARE}}


def gain_study(cfg: Config, out: Path, workers: int | None = None) -> dict:
    """Final error and torque TV of each law of sweeps/gain_pareto.yaml at each
    of its alphas, and each law's best final error within TV_BUDGET."""
    spec, rows = run_study("gains", cfg, Path(out) / "gains", workers)
    (alpha,) = spec.grid
    laws = {law: [{"alpha": float(a),
                   "final_error_rad": _cell(rows, law, {alpha.key: a}, "final_error_rad"),
                   "torque_tv": _cell(rows, law, {alpha.key: a}, "torque_tv")}
                  for a in alpha.values] for law in spec.controllers}
    best = {}
    for law, points in laws.items():
        within = [p for p in points if p["torque_tv"] <= TV_BUDGET]
        best[law] = min(within, key=lambda p: p["final_error_rad"]) if within else None
    return {"alphas": list(alpha.values), "laws": laws, "tv_budget": TV_BUDGET,
            "best_within_budget": best}


def run_studies(cfg: Config, out: Path, studies, workers: int | None = None) -> dict:
    """Runs each of ``studies`` (envelope, gains) into ``out``: JSON and figures."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    done = {}
    if "envelope" in studies:
        done["envelope"] = envelope(cfg, out, workers)
        (out / "envelope.json").write_text(json.dumps(done["envelope"], indent=2) + "\n")
        plots.envelope_heatmaps(done["envelope"], out)
    if "gains" in studies:
        done["gains"] = gain_study(cfg, out, workers)
        (out / "gain_study.json").write_text(json.dumps(done["gains"], indent=2) + "\n")
        plots.gain_study(done["gains"], out)
    return done


def run_with_studies(exp: Experiment, scenario: Scenario | Config, out, meshcat=None,
                     runs=None) -> dict:
    """``exp.run`` and then, for the joints experiment, the studies of
    ``joints.studies`` into ``out`` (also when a run stopped early: the
    studies do not depend on its runs; its ExperimentFailed is raised after)."""
    sc = Scenario.of(scenario)
    cfg, failed = sc.cfg, None
    try:
        runs = exp.run(sc, out, meshcat, runs=runs)
    except ExperimentFailed as e:
        failed = e
    if exp.name == "joints" and cfg.joints.studies and out is not None:
        run_studies(cfg, out, cfg.joints.studies)
    if failed is not None:
        raise failed
    return runs

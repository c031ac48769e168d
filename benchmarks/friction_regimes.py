"""How much of the friction cone a sliding fingertip uses, per contact model.

    python benchmarks/friction_regimes.py [OUT_DIR] [SAMPLES] [SHAPE] [KEY=VALUE ...]

The grasp metric ``left_friction_cone`` (a diagnostic, once the success
criterion ``slipped``) is min over the hold of mu F_n - |f_t| < 0: a contact
force outside (or on) its friction cone. Whether a sliding contact
gets there depends on the contact model's friction, so this measures it: the
first SAMPLES draws (default 60) of sweeps/grasp_robustness.yaml whose object
is SHAPE (default box), AFIM's grasp on the default preset (hydroelastic) and
on the fast one (point contact), sampled every 10 ms over the first 0.6 s of
force control (the rise, where the fast preset's slips were). Per finger in
contact (F_n > 0.5 N): its friction use |f_t| / (mu F_n), from the contact
sensor's ports as the metric takes them, and its slip speed, the tangential
velocity of the distal link against the object at the sensor's contact point
p_WC_i (mm/s; the plant's Jacobians). Writes OUT_DIR/friction_regimes.json
(default out/bench): per preset, the friction use by slip-speed band, and per
sample the largest slip speed and the least margin; `python -m bh_drake.docs
render` shows docs/bench/friction_regimes.json in docs/performance.md.
KEY=VALUE (YAML values, e.g. plant.discrete_contact_approximation=tamsi) set
config keys on both presets, to see which part of the contact model it is.
"""
import json
import sys
from pathlib import Path

import numpy as np
import yaml
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator

from bh_drake.config import from_dict, to_dict
from bh_drake.diagrams import build_grasp_diagram
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.sampled_station import loop_adder
from bh_drake.hands.paper.kinematics import FINGERS
from bh_drake.sweep.sampling import draw_sample, sample_config
from bh_drake.sweep.spec import load_spec
from bh_drake.sweep.task import with_controller

SPEC = Path(__file__).resolve().parent.parent / "sweeps" / "grasp_robustness.yaml"
BANDS = ((0.0, 0.2), (0.2, 1.0), (1.0, 3.0), (3.0, np.inf))   # slip speed, mm/s
WINDOW, EVERY, IN_CONTACT = 0.6, 0.01, 0.5                     # s, s, N


def point_velocity(plant, context, body, p_W):
    """v_W (m/s) of the point of ``body`` at p_W (W frame)."""
    X = plant.EvalBodyPoseInWorld(context, body)
    J = plant.CalcJacobianTranslationalVelocity(
        context, JacobianWrtVariable.kV, body.body_frame(), X.inverse().multiply(p_W),
        plant.world_frame(), plant.world_frame())
    return J @ plant.GetVelocities(context)


def finger_rows(gd, root, mu):
    """(friction use, slip mm/s, margin N) of each finger in contact, now."""
    station, plant = gd.station.system, gd.station.plant
    sc, pc = station.GetMyContextFromRoot(root), plant.GetMyContextFromRoot(root)
    port = {name: station.GetOutputPort(name).Eval(sc).reshape(-1, 3) for name in
            ("contact_forces", "contact_points", "contact_normals")}
    fn = station.GetOutputPort("normal_forces").Eval(sc)
    obj = plant.GetBodyByName("object")
    rows = []
    for i, finger in enumerate(FINGERS):
        if fn[i] < IN_CONTACT:
            continue
        n, p = port["contact_normals"][i], port["contact_points"][i]
        ft = np.linalg.norm(port["contact_forces"][i] - fn[i] * n)
        v = (point_velocity(plant, pc, plant.GetBodyByName(f"{finger}_distal_link"), p)
             - point_velocity(plant, pc, obj, p))
        slip = np.linalg.norm(v - (v @ n) * n) * 1e3
        rows.append((ft / (mu * fn[i]), slip, mu * fn[i] - ft))
    return rows


def _set(config: dict, key: str, value) -> dict:
    node = config
    *parents, leaf = key.split(".")
    for part in parents:
        node = node[part]
    node[leaf] = value
    return config


def sample_rows(spec, sample, preset: str, overrides=()):
    """Every finger_rows of AFIM's grasp of ``sample`` over the window, with
    ``overrides`` ((key, value), ...) set on its config."""
    if preset != "default":
        spec = spec.with_config(preset)
    config = with_controller(spec.experiment, to_dict(sample_config(spec, sample)), "afim")
    for key, value in overrides:
        _set(config, key, value)
    cfg = from_dict(config)
    setup = make_grasp_setup(cfg)
    gd = build_grasp_diagram(cfg, setup, "afim", None, None, add_station=loop_adder(cfg))
    simulator = Simulator(gd.diagram)
    rows = []
    for t in setup.t_grasp + np.arange(EVERY, WINDOW + EVERY / 2, EVERY):
        simulator.AdvanceTo(t)
        rows += finger_rows(gd, simulator.get_context(), cfg.object.friction)
    return np.array(rows).reshape(-1, 3)


def bands(rows) -> list:
    """Friction use by slip-speed band: rows, median and 90th percentile."""
    out = []
    for lo, hi in BANDS:
        use = rows[(rows[:, 1] >= lo) & (rows[:, 1] < hi), 0]
        out.append({"slip_mm_s": [lo, None if np.isinf(hi) else hi], "rows": int(use.size),
                    "median_use": float(np.median(use)) if use.size else None,
                    "p90_use": float(np.percentile(use, 90)) if use.size else None})
    return out


def main(out: Path, samples: int, shape: str, overrides=()) -> dict:
    spec = load_spec(SPEC)
    drawn = [draw_sample(spec, i) for i in range(samples)]
    chosen = [s for s in drawn if s.params["object.shape"] == shape]
    doc = {"spec": "sweeps/grasp_robustness.yaml", "shape": shape, "samples_drawn": samples,
           "window_s": WINDOW, "every_s": EVERY, "in_contact_n": IN_CONTACT,
           "overrides": dict(overrides), "presets": {}}
    for preset in ("default", "fast"):
        per_sample, every = [], []
        for s in chosen:
            try:
                rows = sample_rows(spec, s, preset, overrides)
            except Exception as e:      # the planner refuses some draws: not a contact
                per_sample.append({"sample_id": s.sample_id, "error": str(e).splitlines()[0]})
                continue
            every.append(rows)
            per_sample.append({"sample_id": s.sample_id,
                               "max_slip_mm_s": float(rows[:, 1].max()) if rows.size else None,
                               "max_use": float(rows[:, 0].max()) if rows.size else None,
                               "min_margin_n": float(rows[:, 2].min()) if rows.size else None})
        rows = np.concatenate(every) if every else np.zeros((0, 3))
        doc["presets"][preset] = {"bands": bands(rows), "samples": per_sample}
    out.mkdir(parents=True, exist_ok=True)
    (out / "friction_regimes.json").write_text(json.dumps(doc, indent=2) + "\n")
    return doc


if __name__ == "__main__":
    pairs = [arg.split("=", 1) for arg in sys.argv[4:]]
    result = main(Path(sys.argv[1] if len(sys.argv) > 1 else "out/bench"),
                  int(sys.argv[2]) if len(sys.argv) > 2 else 60,
                  sys.argv[3] if len(sys.argv) > 3 else "box",
                  [(key, yaml.safe_load(value)) for key, value in pairs])
    print(json.dumps({p: d["bands"] for p, d in result["presets"].items()}, indent=1))

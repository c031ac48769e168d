"""The hardware path in lockstep against the in-process sampled loop (cfg.loop)
at the same period: does the loop over LCM differ from cfg.loop by anything
but its timing, and by how much?

    python benchmarks/lockstep_vs_loop.py OUT_DIR [DELAY_MS ...]

Runs the grasp (AFIM) on bh8_280_lcm in lockstep (``grasp --lcm memq://``)
and in one diagram with cfg.loop = (1 / lcm.control_rate, d) for each delay d
(default 0 1 2 3 ms); compares the driver's ground truth (hand and object
state at its status instants) with the in-process run's at the same instants.
Writes OUT_DIR/lockstep_vs_loop.json; docs/hardware.md renders a copy in
docs/hardware/ (python -m bh_drake.docs render).
"""
import json
import sys
from pathlib import Path

import numpy as np

from bh_drake.hardware.control import run_grasp_lcm
from bh_drake.hardware.study import simulate_loop_grasp
from bh_drake.load import load_config
from bh_drake.metrics import finger_force_errors

PRESET, LAW = "bh8_280_lcm", "afim"


def compare(driver: dict, run) -> dict:
    """Largest differences of the in-process run from the driver's truth at the
    instants both logged, and the first instant the hand's state differs."""
    td, ti = np.round(driver["t"], 9), np.round(run.t, 9)
    common, ia, ib = np.intersect1d(td, ti, return_indices=True)
    x = np.abs(driver["hand_state"][ia] - run.hand_state[ib])
    n = x.shape[1] // 2
    dp = np.linalg.norm(driver["object_state"][ia, 4:7] - run.object_state[ib, 4:7], axis=1)
    differs = np.nonzero(x.max(axis=1) > 0.0)[0]
    return {"instants": int(common.size), "max_q_diff_rad": float(x[:, :n].max()),
            "max_v_diff_rad_s": float(x[:, n:].max()),
            "max_object_position_diff_mm": float(1e3 * dp.max()),
            "first_differing_s": float(common[differs[0]]) if differs.size else None,
            "force_ss_error_rel": _rel(run), "ok": bool(run.status.ok)}


def _rel(run) -> float:
    """The largest finger's force error / its F_d in the grip's window, as the
    run over LCM reports it (hardware.control.run_grasp_lcm)."""
    hold = run.t < run.force_window_end
    return float(np.max(finger_force_errors(run.t[hold], run.normal_forces[hold],
                                            run.setup.force_targets, run.setup.t_grasp)
                        / run.setup.force_targets))


def main(out: Path, delays_ms) -> dict:
    cfg = load_config(PRESET)
    period = 1.0 / cfg.lcm.control_rate
    lockstep = run_grasp_lcm(cfg, "memq://", out / "lockstep", LAW)[LAW]
    driver = dict(np.load(out / "lockstep" / "driver_log.npz"))
    first = json.loads((out / "lockstep" / "metrics.json").read_text())["over_lcm"]["driver"]
    rows = []
    for d in delays_ms:
        run = simulate_loop_grasp(load_config(PRESET), LAW, period, d * 1e-3)
        rows.append({"delay_ms": d, **compare(driver, run),
                     "force_ss_error_n": run.metrics["force_ss_error_n"]})
    doc = {"preset": PRESET, "law": LAW, "period_ms": period * 1e3,
           "lockstep": {"force_ss_error_rel": lockstep["force_ss_error_rel"],
                        "force_ss_error_n": lockstep["force_ss_error_n"],
                        "round_trip_p50_ms": lockstep["round_trip_p50_ms"],
                        "first_command_applied_s": first["first_command_s"]},
           "rows": rows}
    out.mkdir(parents=True, exist_ok=True)
    (out / "lockstep_vs_loop.json").write_text(json.dumps(doc, indent=1) + "\n")
    return doc


if __name__ == "__main__":
    delays = [float(x) for x in sys.argv[2:]] or [0.0, 1.0, 2.0, 3.0]
    print(json.dumps(main(Path(sys.argv[1]), delays), indent=1))

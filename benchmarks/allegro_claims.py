"""What of the paper runs on the Allegro hand: the Allegro's table of
docs/hands.md, measured.

    python benchmarks/allegro_claims.py [OUT_DIR]

Runs the joints experiment (HOSM, SMC, CTC on its 16 joints) and the grasp
(AFIM, IMC, imc_surface: the four tips on a sphere) and the manipulate
experiment (object-space HOSM and CTC lifting and rolling it) on the
`allegro` preset, HOSM and AFIM over LCM in lockstep with its driver on the
`allegro_lcm` preset (AFIM at its loop's rate and at LCM_FAST_RATE), and keeps the line a lift beyond its reach is refused
with (manipulation.lift=LIFT_TOO_FAR). Writes OUT_DIR/allegro_claims.json
(default docs/hands); `python -m bh_drake.docs render` writes docs/hands.md's
block from docs/hands/. Every law runs at the shared preset's gains, tuned
for the Barrett hands, not for the Allegro.
"""
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from bh_drake.config import ConfigError
from bh_drake.experiments.grasp import grip_window_end, simulate_grasp
from bh_drake.experiments.manipulate import simulate_manipulations
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.experiments.joints import simulate_joint_controller
from bh_drake.hands import hand_of
from bh_drake.hardware.control import run_grasp_lcm, run_joints_lcm
from bh_drake.load import load_config

JOINT_LAWS, GRASP_LAWS = ("hosm", "smc", "ctc"), ("afim", "imc", "imc_surface")
KEYS = ("final_error_rad", "torque_tv", "saturated_fraction")
GRASP_KEYS = ("force_ss_error_n", "force_overshoot_n", "support_removed_drift_mm")
OBJECT_LAWS = ("hosm", "ctc")
OBJECT_KEYS = ("pos_final_mm", "ori_final_rad", "pos_rms_mm", "ori_rms_rad", "object_dropped")
LIFT_TOO_FAR = 0.05         # m, beyond the thumb's reach
LCM_FAST_RATE = 1000.0      # Hz, the loop at the plant's step (lcm.control_rate, status_rate)


def joints(preset: str) -> dict:
    cfg = load_config(preset)
    return {law: {k: simulate_joint_controller(cfg, law).metrics[k] for k in KEYS}
            for law in JOINT_LAWS}


def grasp(preset: str) -> dict:
    cfg = load_config(preset)
    out = {"desired_force_n": cfg.grasp.desired_force, "object": cfg.object.shape}
    for law in GRASP_LAWS:
        run = simulate_grasp(cfg, law)
        m = run.metrics
        out[law] = {**{k: m[k] for k in GRASP_KEYS}, "object_dropped": m["object_dropped"],
                    "force_ripple_n": ripple(cfg, run.t, run.normal_forces)}
    return out


def over_lcm(preset: str) -> dict:
    cfg = load_config(preset)
    with tempfile.TemporaryDirectory() as tmp:
        m = run_joints_lcm(cfg, "memq://", Path(tmp))["hosm"]
    return {"final_error_rad": m["final_error_rad"], "control_rate_hz": cfg.lcm.control_rate}


def grasp_over_lcm(preset: str, rate: float | None = None) -> dict:
    """AFIM's grip over LCM in lockstep (at ``rate`` Hz, None: the preset's),
    its ripple and where the sphere was at the controller's last command and at
    the end."""
    rates = [] if rate is None else [f"lcm.control_rate={rate}", f"lcm.status_rate={rate}"]
    cfg = load_config(preset, rates)
    with tempfile.TemporaryDirectory() as tmp:
        m = run_grasp_lcm(cfg, "memq://", Path(tmp))["afim"]
        d = json.loads((Path(tmp) / "driver_metrics.json").read_text())["driver"]
        log = np.load(Path(tmp) / "log.npz")
    return {"control_rate_hz": cfg.lcm.control_rate,
            "force_ripple_n": ripple(cfg, log["t"], log["normal_forces"]),
            **{k: m[k] for k in ("force_ss_error_n", "force_ss_error_rel", "force_overshoot_n")},
            **{k: d[k] for k in ("object_displacement_at_last_command_mm",
                                 "object_displacement_mm", "malformed_commands")}}


def ripple(cfg, t, fn) -> float:
    """The largest finger's standard deviation of F_n (N) over the window
    force_ss_error_n averages (the last 20% of the grip's own window)."""
    setup = make_grasp_setup(cfg)
    hold = (t >= setup.t_grasp) & (t < grip_window_end(cfg, setup, False))
    th, fh = t[hold], fn[hold]
    return float(fh[th >= th[0] + 0.8 * (th[-1] - th[0])].std(axis=0).max())


def manipulate(preset: str) -> dict:
    cfg = load_config(preset)
    runs = simulate_manipulations(cfg, OBJECT_LAWS)
    m = cfg.manipulation
    return {"lift_m": m.lift, "roll_rad": m.roll, "roll_axis": list(m.roll_axis),
            **{law: {k: runs[law].metrics[k] for k in OBJECT_KEYS} for law in OBJECT_LAWS}}


def refusal(preset: str, lift: float) -> str | None:
    """The one line manipulate is refused with at ``lift`` (m; None: it runs)."""
    cfg = load_config(preset, [f"manipulation.lift={lift}"])
    try:
        hand_of(cfg).check_experiment(cfg, "manipulate", make_grasp_setup(cfg))
    except ConfigError as e:
        return str(e)
    return None


def main(out: Path) -> dict:
    doc = {"preset": "allegro", "joints": joints("allegro"),
           "lcm": {"preset": "allegro_lcm", "hosm": over_lcm("allegro_lcm"),
                   "afim": [grasp_over_lcm("allegro_lcm"),
                            grasp_over_lcm("allegro_lcm", LCM_FAST_RATE)]},
           "grasp": grasp("allegro"), "manipulate": manipulate("allegro"),
           "lift_too_far": {"lift_m": LIFT_TOO_FAR, "refusal": refusal("allegro", LIFT_TOO_FAR)}}
    out.mkdir(parents=True, exist_ok=True)
    (out / "allegro_claims.json").write_text(json.dumps(doc, indent=1) + "\n")
    return doc


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/hands")), indent=1))

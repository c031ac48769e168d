"""How often AFIM's claim holds over LCM, by F_d: driver-sim and the controller
as two processes (benchmarks/lcm_loop.py's runs), repeated.

    python benchmarks/lcm_tally.py OUT_DIR [RUNS [F_D ...]]

For each F_d (N, default 1.2 and 1.8: the bh8_280_lcm preset's and the bh8_280
preset's), RUNS times (default 8): a grasp run to its end and a grasp whose
controller is killed once the support is gone. Each run's outcome is judged by
the claims tests/test_lockstep.py asserts in lockstep: AFIM within 5% of F_d with the box
moved < 5 mm, and the box moved < 2 mm from the last command to the end of the
killed run and ended < 5 mm from where the grasp holds it. Beside them: the
largest flexion torque commanded (against the clutch's breakaway torque), the
fingers whose clutch broke away (the status's clutch_engaged) and the driver's
real-time rate while commanded (the host's share of the outcome). Writes OUT_DIR/lcm_tally.json; docs/hardware.md is
rendered from a copy in docs/hardware/ (python -m bh_drake.docs render).
"""
import json
import os
import sys
from pathlib import Path

import numpy as np
from lcm_loop import run

from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.load import load_config

PRESET = "bh8_280_lcm"


def sample(out: Path, force: float, kill_after: float) -> dict:
    sets = ["--set", f"grasp.desired_force={force}"]
    grasp = run(out / "grasp", PRESET, "grasp", sets=sets)
    kill = run(out / "kill", PRESET, "grasp", kill_after, sets=sets)
    err = grasp["controller"]["force_ss_error_rel"]
    moved = grasp["driver"]["object_displacement_mm"]
    log = np.load(out / "grasp" / "grasp" / "log.npz")
    actuation, clutch = log["actuation"], log["clutch_engaged"]
    return {"force_ss_error_rel": err, "object_displacement_mm": moved,
            "afim_holds": bool(err <= 0.05 and moved < 5.0),
            "moved_after_kill_mm": kill["object_moved_after_last_command_mm"],
            "object_displacement_killed_mm": kill["driver"]["object_displacement_mm"],
            # still where the grip holds it, not lying still where it fell
            "held_after_kill": bool(kill["object_moved_after_last_command_mm"] < 2.0
                                    and kill["driver"]["object_displacement_mm"] < 5.0),
            "peak_flexion_torque_nm": float(np.max(actuation[:, 1:])),    # motor 0: spread
            "clutches_broken_away": int(np.sum(np.min(clutch, axis=0) < 0.5)),
            "driver_realtime_rate": grasp["driver"]["realtime_rate_commanded"],
            "driver_realtime_rate_killed": kill["driver"]["realtime_rate_commanded"],
            "load_average_1min": os.getloadavg()[0]}


def main(argv):
    out = Path(argv[0])
    runs = int(argv[1]) if len(argv) > 1 else 8
    forces = [float(f) for f in argv[2:]] or [1.2, 1.8]
    cfg = load_config(PRESET)
    setup = make_grasp_setup(cfg)
    kill_after = setup.withdraw_start(False) + cfg.grasp.withdraw_time + 0.4
    doc = {"preset": PRESET, "preset_desired_force": cfg.grasp.desired_force,
           "breakaway_torque_nm": cfg.hand.driver.breakaway_torque,
           "cpus": os.cpu_count(), "runs": runs, "forces": {}}
    for force in forces:
        doc["forces"][f"{force:g}"] = [sample(out / f"f{force:g}" / str(i), force, kill_after)
                                       for i in range(runs)]
        print(f"F_d {force:g} N: AFIM within 5% in "
              f"{sum(s['afim_holds'] for s in doc['forces'][f'{force:g}'])} of {runs}")
    (out / "lcm_tally.json").write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {out / 'lcm_tally.json'}")


if __name__ == "__main__":
    main(sys.argv[1:])

"""docs/hardware.md's tally of the BH8-280 over LCM (its HandLcm.doc_blocks):
benchmarks/lcm_tally.py's repeated two-process runs by F_d, copied to
docs/hardware/lcm_tally.json, with the clutches' outcome beside the claims."""
from __future__ import annotations

import json
import statistics
from pathlib import Path

from ...report import format_value as v

TALLY = Path("docs/hardware/lcm_tally.json")


def tally_blocks(root: Path) -> dict:
    """{"lcm_tally": its table}, or {} before benchmarks/lcm_tally.py has run."""
    path = root / TALLY
    return {"lcm_tally": tally_block(json.loads(path.read_text()))} if path.exists() else {}


def tally_block(doc: dict) -> str:
    """benchmarks/lcm_tally.py's repeats: per F_d, how many two-process runs
    kept each claim, with the force errors and the driver's real-time rates."""
    out = [f"Preset `{doc['preset']}` (its F_d {v(doc['preset_desired_force'])} N), "
           f"{doc['cpus']} cores, {doc['runs']} runs per F_d, each a grasp to its end and "
           "a grasp whose controller is killed.", "",
           "| F_d (N) | AFIM within 5% | held after the kill | force error / F_d, median "
           f"(worst) | runs where a clutch broke away | flexion torque commanded, largest "
           f"in the others (breakaway {v(doc['breakaway_torque_nm'])} N m) | "
           "driver real-time rate, least |", "|---|---|---|---|---|---|---|"]
    for force, runs in doc["forces"].items():
        errs = sorted(100 * r["force_ss_error_rel"] for r in runs)
        kept = [r["peak_flexion_torque_nm"] for r in runs if not r["clutches_broken_away"]]
        rates = [r[k] for r in runs for k in ("driver_realtime_rate",
                                              "driver_realtime_rate_killed")]
        out.append(f"| {force} | {sum(r['afim_holds'] for r in runs)} of {len(runs)} | "
                   f"{sum(r['held_after_kill'] for r in runs)} of {len(runs)} | "
                   f"{v(statistics.median(errs))}% ({v(errs[-1])}%) | "
                   f"{sum(r['clutches_broken_away'] > 0 for r in runs)} of {len(runs)} | "
                   f"{v(max(kept)) + ' N m' if kept else '(none)'} | "
                   f"{v(min(rates))} |")
    return "\n".join(out)

"""docs/hands.md's table of the paper's claims on the Allegro hand, from
docs/hands/allegro_claims.json (benchmarks/allegro_claims.py writes it;
``python -m bh_drake.docs render`` asks the hand for its block,
Hand.claims_block)."""
from __future__ import annotations

from ...report import format_value as v
from ...report import refusal_cell


def claims_block(doc: dict) -> str:
    """docs/hands.md's table of the paper's claims on the Allegro hand
    (benchmarks/allegro_claims.py)."""
    j, lcm = doc["joints"], doc["lcm"]
    return "\n".join([
        f"`python benchmarks/allegro_claims.py` (presets `{doc['preset']}` and "
        f"`{lcm['preset']}`; every law at the shared preset's gains, tuned for the Barrett "
        "hands, not for the Allegro):", "",
        "| claim | the Allegro hand |", "|---|---|",
        "| joint HOSM beats SMC and CTC (`final_error_rad`, `joints`, 16 joints) | "
        + ", ".join(f"{k.upper()} {v(j[k]['final_error_rad'])}" for k in j) + " |",
        f"| HOSM does not chatter (`torque_tv`, N m/s) | {v(j['hosm']['torque_tv'])} against "
        f"SMC's {v(j['smc']['torque_tv'])}; SMC at its effort limit in "
        f"{v(100 * j['smc']['saturated_fraction'])}% of steps |",
        f"| HOSM over LCM (`final_error_rad`, in lockstep at {v(lcm['hosm']['control_rate_hz'])}"
        f" Hz) | {v(lcm['hosm']['final_error_rad'])} |",
        _allegro_grasp_row(doc["grasp"]),
        *[_grasp_lcm_row(a) for a in lcm.get("afim", ())],
        "| AFIM reduces the overshoot (`force_overshoot_n`, N) | "
        + ", ".join(f"{LAW_LABELS.get(k, k)} {v(g['force_overshoot_n'])}"
                    for k, g in _laws(doc["grasp"])) + " |",
        *_allegro_manipulate_rows(doc["manipulate"], doc["lift_too_far"])])


def _grasp_lcm_row(a: dict) -> str:
    return (f"| AFIM over LCM (`force_ss_error_rel`, in lockstep at {v(a['control_rate_hz'])} Hz;"
            " the tip forces as `lcmt_scope` beside the status) | "
            f"{v(100 * a['force_ss_error_rel'])}% of F_d, overshoot "
            f"{v(a['force_overshoot_n'])} N, ripple {v(a['force_ripple_n'])} N (the largest "
            "tip's standard deviation of F_n where the error is taken); the sphere "
            f"{v(a['object_displacement_at_last_command_mm'])} mm from its plan at the last "
            f"command, {v(a['object_displacement_mm'])} mm once the motors idle (no gear holds) |")


LAW_LABELS = {"afim": "AFIM", "imc": "IMC", "imc_surface": "IMC at the surface"}


def _laws(g: dict):
    return [(k, x) for k, x in g.items() if isinstance(x, dict)]


def _allegro_manipulate_rows(m: dict, too_far: dict) -> list:
    laws = [(k, x) for k, x in m.items() if isinstance(x, dict)]
    motion = (f"lift {v(1000 * m['lift_m'])} mm, roll {v(m['roll_rad'])} rad about "
              f"{m['roll_axis']}")
    return [f"| object-space HOSM tracks, CTC does not (Figs 6-7; `pos_final_mm`, "
            f"`ori_final_rad`; {motion}) | "
            + ", ".join(f"{k.upper()} {v(x['pos_final_mm'])} mm, {v(x['ori_final_rad'])} rad"
                        + (" (dropped)" if x["object_dropped"] else "") for k, x in laws)
            + " |",
            f"| a lift beyond its reach (`manipulation.lift={too_far['lift_m']}`) | "
            f"{refusal_cell(too_far['refusal'])} |"]


def _allegro_grasp_row(g: dict) -> str:
    held = all(not x["object_dropped"] for _, x in _laws(g))
    return (f"| AFIM holds F_d, IMC does not (`force_ss_error_n`, N; four tips on a "
            f"{g['object']} at F_d {v(g['desired_force_n'])} N) | "
            + ", ".join(f"{LAW_LABELS.get(k, k)} {v(x['force_ss_error_n'])}" for k, x in _laws(g))
            + f"; AFIM's ripple {v(g['afim']['force_ripple_n'])} N"
            + ("; every law held it after the pedestal went" if held else
               "; dropped by " + ", ".join(k for k, x in _laws(g) if x["object_dropped"]))
            + " |")

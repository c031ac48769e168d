"""docs/hands.md's table of the paper's claims on the BH8-280 model and on
the paper's hand, from docs/hands/bh8_280_claims.json
(benchmarks/bh8_280_claims.py writes it; ``python -m bh_drake.docs render``
asks the hand for its block, Hand.claims_block)."""
from __future__ import annotations

from ...report import format_value as v
from ...report import refusal_cell


def _grip_cell(g: dict) -> str:
    return f"{v(g['afim']['force_ss_error_n'])} / {v(g['imc']['force_ss_error_n'])}"


def claims_block(doc: dict) -> str:
    """docs/hands.md's table: the paper's claims on the BH8-280 model and on
    the paper's hand (benchmarks/bh8_280_claims.py)."""
    b, p = doc["bh8_280"], doc["paper_hand"]
    jb, jp = b["joints"], p["joints"]
    gb, gp = b["grasp"], p["grasp"]
    return "\n".join([
        f"`python benchmarks/bh8_280_claims.py` (presets `{b['preset']}` and `{p['preset']}`):",
        "", "| claim | BH8-280 | the paper's hand |", "|---|---|---|",
        "| joint HOSM beats SMC and CTC (`final_error_rad`, `joints`) | "
        + ", ".join(f"{k.upper()} {v(jb[k]['final_error_rad'])}" for k in jb) + " | "
        + ", ".join(f"{k.upper()} {v(jp[k]['final_error_rad'])}" for k in jp) + " |",
        f"| HOSM does not chatter (`torque_tv`, N m/s) | {v(jb['hosm']['torque_tv'])} against "
        f"SMC's {v(jb['smc']['torque_tv'])} | {v(jp['hosm']['torque_tv'])} against "
        f"{v(jp['smc']['torque_tv'])} |",
        f"| AFIM holds F_d, IMC does not (`force_ss_error_n`, AFIM / IMC) | box "
        f"{_grip_cell(gb['box'])} at F_d {v(gb['box']['desired_force_n'])} N, sphere "
        f"{_grip_cell(gb['sphere'])} | box {_grip_cell(gp['box'])} at F_d "
        f"{v(gp['box']['desired_force_n'])} N |",
        f"| the paper's grip of 10 N (box) | {refusal_cell(b['grip_10_n']['box'])} | "
        f"{refusal_cell(p['grip_10_n']['box'])} |",
        f"| object-space lift and roll (Figs 6-7) | {refusal_cell(b['manipulate'])} | "
        f"{refusal_cell(p['manipulate'])} |"])

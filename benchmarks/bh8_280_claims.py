"""What of the paper survives on the BH8-280 model, beside the paper's hand:
the table of docs/hands.md, measured.

    python benchmarks/bh8_280_claims.py [OUT_DIR]

Runs the joints experiment (HOSM, SMC, CTC) and AFIM's and IMC's grasp of the
box and of the sphere on the `bh8_280` preset, and the same joints and box
grasp on the `default` preset (the paper's hand); asks each hand for the
paper's 10 N grip and for the manipulate experiment and keeps each refusal's
line. Writes OUT_DIR/bh8_280_claims.json (default docs/hands); `python -m
bh_drake.docs render` writes docs/hands.md's block from docs/hands/.
"""
import json
import sys
from pathlib import Path

from bh_drake.config import ConfigError
from bh_drake.experiments.grasp import simulate_grasp
from bh_drake.experiments.joints import simulate_joint_controller
from bh_drake.grasp_setup import make_grasp_setup
from bh_drake.hands import hand_of
from bh_drake.load import load_config

JOINT_LAWS, GRASP_LAWS = ("hosm", "smc", "ctc"), ("afim", "imc")


def joints(preset: str) -> dict:
    cfg = load_config(preset)
    return {law: {k: simulate_joint_controller(cfg, law).metrics[k]
                  for k in ("final_error_rad", "torque_tv")} for law in JOINT_LAWS}


def grasp(preset: str, shape: str) -> dict:
    cfg = load_config(preset, [f"object.shape={shape}"])
    out = {"desired_force_n": cfg.grasp.desired_force}
    for law in GRASP_LAWS:
        run = simulate_grasp(cfg, law)
        out[law] = {"force_ss_error_n": run.metrics["force_ss_error_n"],
                    "object_dropped": run.metrics["object_dropped"]}
    return out


def refusal(preset: str, overrides, experiment: str | None = None) -> str | None:
    """The one line a config is refused with (None if it is not)."""
    cfg = load_config(preset, list(overrides))
    try:
        setup = make_grasp_setup(cfg)
        if experiment:
            hand_of(cfg).check_experiment(cfg, experiment, setup)
    except ConfigError as e:
        return str(e)
    return None


def main(out: Path) -> dict:
    doc = {"bh8_280": {"preset": "bh8_280", "joints": joints("bh8_280"),
                       "grasp": {s: grasp("bh8_280", s) for s in ("box", "sphere")}},
           "paper_hand": {"preset": "default", "joints": joints("default"),
                          "grasp": {"box": grasp("default", "box")}}}
    for hand, preset in (("bh8_280", "bh8_280"), ("paper_hand", "default")):
        doc[hand]["grip_10_n"] = {s: refusal(preset, ["grasp.desired_force=10.0",
                                                      f"object.shape={s}"])
                                  for s in ("box", "sphere")}
        doc[hand]["manipulate"] = refusal(preset, [], "manipulate")
    out.mkdir(parents=True, exist_ok=True)
    (out / "bh8_280_claims.json").write_text(json.dumps(doc, indent=1) + "\n")
    return doc


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1] if len(sys.argv) > 1 else "docs/hands")), indent=1))

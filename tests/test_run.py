"""``bh-drake run``: both presets, side by side, run at once on the local cluster
and equal to the same runs done one after another."""
import json

from bh_drake.load import load_config
from bh_drake.run_all import run_all

SHORT = ["duration=0.6", "joints.ramp_time=0.2", "joints.controllers=[hosm, ctc]",
         "grasp.approach_time=0.5", "grasp.settle_time=0.1", "grasp.hold_time=1.0",
         "grasp.takeover_time=0.2", "grasp.withdraw_time=0.2", "grasp.unsupported_time=0.3",
         "grasp.controllers=[afim, imc]", "manipulation.grasp_time=0.5",
         "manipulation.settle_time=0.1", "manipulation.move_time=0.3",
         "manipulation.hold_time=0.1", "manipulation.controllers=[hosm]"]


def _metrics(doc):
    """Every experiment's per-controller metrics (configs and statuses aside)."""
    out = {k: v["controllers"] for k, v in doc.items() if isinstance(v, dict) and
           "controllers" in v}
    out["paper"] = {k: v["controllers"] for k, v in doc["paper"].items()}
    return out


def test_run_writes_both_presets_and_equals_a_serial_run(tmp_path, capsys):
    cfg, paper = load_config(overrides=SHORT), load_config("paper", SHORT)
    parallel = run_all(cfg, tmp_path / "par", paper=paper, workers=2)
    printed = capsys.readouterr().out
    serial = run_all(cfg, tmp_path / "ser", paper=paper, workers=1)
    assert _metrics(parallel) == _metrics(serial)
    assert set(parallel["paper"]) == {"joints", "grasp", "manipulate"}
    for name in ("joints", "grasp", "manipulate"):
        doc = json.loads((tmp_path / "par" / "paper" / name / "metrics.json").read_text())
        assert doc["config"]["preset"] == "paper"
    on_disk = json.loads((tmp_path / "par" / "metrics.json").read_text())
    assert _metrics(on_disk) == _metrics(parallel)
    # The tables give both presets' columns side by side, named apart from the
    # paper's claims; the approach's peak torque is computed.
    assert "paper preset: hosm" in printed and "paper preset: afim" in printed
    assert "paper's claim" in printed and "paper:" not in printed
    approach = parallel["pipeline"]["controllers"]["hosm+afim"]["approach"]
    assert approach["peak_torque_nm"] > 0 and "settled" in approach

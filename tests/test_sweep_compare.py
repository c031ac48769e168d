"""bh-drake sweep-compare: two sweeps of the same draws paired by
(sample_id, controller); success agreement, rank correlations, the cases that
disagree. Synthetic rows (no simulation)."""
import json
import math

import numpy as np
import pandas as pd
import pytest

from bh_drake import cli
from bh_drake.sweep.compare import compare_sweeps, rank_correlation
from bh_drake.sweep.spec import dump_spec, parse_spec
from sweep_util import joints_spec


def _sweep(path, success, error, config=None):
    spec = parse_spec(joints_spec(samples=1)).with_config(config)
    (path / "results").mkdir(parents=True)
    dump_spec(spec, path / "spec.yaml")
    n = len(success)
    rows = pd.DataFrame({"sample_id": np.arange(n), "seed": 7,
                         "uncertainty.mass_scale": np.linspace(0.8, 1.3, n),
                         "disturbance.frequency": 1.0, "disturbance.amplitude": 0.005,
                         "controller": "hosm", "status": "ok", "success": success,
                         "final_error_rad": error})
    for m in ("settling_time_s", "overshoot_rad", "rms_error_rad", "torque_tv",
              "peak_torque_nm", "saturated_fraction"):
        rows[m] = np.nan
    rows.to_parquet(path / "results" / "part-000000.parquet")


def test_rank_correlation_is_spearman():
    assert rank_correlation([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert rank_correlation([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    # monotone but not linear: Spearman 1, Pearson < 1
    assert rank_correlation([1, 2, 3, 4], [1, 10, 100, 1000]) == pytest.approx(1.0)
    assert rank_correlation([1, 3, 2, 4], [1, 2, 3, 4]) == pytest.approx(0.8)
    assert math.isnan(rank_correlation([1, 2], [1, 2]))


def test_agreement_and_disagreeing_cases(tmp_path, capsys):
    a, b = tmp_path / "default", tmp_path / "fast"
    _sweep(a, [True, True, False, True], [1e-4, 2e-4, 5e-3, 3e-4])
    _sweep(b, [True, False, False, True], [1e-4, 2e-3, 6e-3, 4e-4], config="fast")
    doc = compare_sweeps(a, b)
    r = doc["controllers"]["hosm"]
    assert doc["configs"] == ["default", "fast"]
    assert r["pairs"] == 4 and r["agree"] == 3 and r["success_agreement"] == 0.75
    assert [c["sample_id"] for c in r["disagreeing"]] == [1]
    # ranks 1 2 4 3 against 1 3 4 2
    assert r["rank_correlation"]["final_error_rad"] == pytest.approx(0.8)
    assert math.isnan(r["rank_correlation"]["torque_tv"])
    assert cli.main(["sweep-compare", str(a), str(b)]) == 0
    out = capsys.readouterr().out
    assert "success agreement 75.0%" in out and "sample 1" in out
    assert json.loads((a / "compare_fast.json").read_text())["pairs"] == 4


def test_other_draws_are_refused(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    _sweep(a, [True], [1e-4])
    _sweep(b, [True], [1e-4])
    spec = parse_spec(joints_spec(samples=1, seed=8))
    dump_spec(spec, b / "spec.yaml")
    assert cli.main(["sweep-compare", str(a), str(b)]) == 2
    assert "not the same draws" in capsys.readouterr().err

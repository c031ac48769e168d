"""docs/sweeps.md's results block comes from docs/sweeps/*.json, and its
numbers are the rows' (bh_drake.docs_sweeps)."""
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import yaml

from bh_drake import docs_sweeps
from bh_drake.docs import apply_blocks, main

ROOT = Path(__file__).resolve().parent.parent


def _rows():
    """Eight simulated AFIM runs, x = 1..8, the two of the top quartile failing,
    one refused (error) and one IMC run."""
    rows = [{"controller": "afim", "status": "ok", "x": float(i), "success": i <= 6}
            for i in range(1, 9)]
    return rows + [{"controller": "afim", "status": "error", "x": 9.0, "success": False},
                   {"controller": "imc", "status": "ok", "x": 1.0, "success": True}]


def test_by_quartile_counts_the_methods_simulated_runs_only():
    q = docs_sweeps.by_quartile(_rows(), "afim", ["x"])["x"]
    assert q["runs"] == [2, 2, 2, 2]
    assert q["success_rate"] == [1.0, 1.0, 1.0, 0.0]
    assert q["edges"] == [1.0, 3.0, 5.0, 7.0, 8.0]


def test_near_bound_counts_simulated_runs_within_a_tenth_of_a_bound():
    criteria = {"e": {"max": 0.2}, "dropped": {"equals": False}, "d": {"max": 1.0}}
    rows = [{"controller": "a", "status": "ok", "e": e, "d": d}
            for e, d in ((0.19, 0.5), (0.215, 0.5), (0.17, 0.5), (0.05, 1.09), (0.05, None))]
    rows += [{"controller": "a", "status": "error", "e": 0.2, "d": 0.5},
             {"controller": "b", "status": "ok", "e": 0.2, "d": 0.5}]
    assert docs_sweeps.near_bound(rows, "a", criteria) == 3


def test_the_same_rows_are_judged_by_both_criteria_and_the_changes_named():
    criteria = {"force_ss_error_n": {"max": 0.2}, "contact_slip_mm": {"max": 2.0},
                "object_rotation_deg": {"max": 2.0}}
    def row(slip, rot, cone, status="ok"):
        return {"controller": "afim", "status": status, "force_ss_error_n": 0.1,
                "contact_slip_mm": slip, "object_rotation_deg": rot, "left_friction_cone": cone}
    rows = [row(0.5, 0.1, False), row(8.0, 0.2, False), row(3.0, 5.0, False),
            row(0.5, 0.1, True), row(None, None, None, "error")]
    change = docs_sweeps.criterion_change(rows, criteria)
    assert change["previous_criteria"] == {"force_ss_error_n": {"max": 0.2},
                                           "left_friction_cone": {"equals": False}}
    c = change["controllers"]["afim"]
    assert (c["n"], c["previous"], c["now"], c["to_fail"], c["to_pass"]) == (5, 3, 2, 2, 1)
    assert c["failed_by"] == {"contact_slip_mm": 2, "object_rotation_deg": 1}
    assert docs_sweeps.criterion_change(rows, {"force_ss_error_n": {"max": 0.2}}) is None


def test_rows_are_judged_again_by_a_criterion_changed_since_the_run():
    rows = [{"controller": "hosm", "status": "ok", "pos_final_mm": 0.1, "contact_slip_mm": s}
            for s in (0.5, 3.0, 3.5)] + [{"controller": "hosm", "status": "error"}]
    now = docs_sweeps.judged(rows, {"pos_final_mm": {"max": 1.0}})["hosm"]
    assert (now["n"], now["successes"]) == (4, 3)
    run = docs_sweeps.judged(rows, {"pos_final_mm": {"max": 1.0},
                                    "contact_slip_mm": {"max": 2.0}})["hosm"]
    assert run["successes"] == 1 and run["success_ci95"][1] < now["success_ci95"][1]


def test_numeric_parameters_leave_out_choices():
    spec = {"parameters": {"a": {"uniform": [0, 1]}, "b": {"choice": ["box"]},
                           "c": {"loguniform": [1, 10]}}}
    assert docs_sweeps.numeric_parameters(spec) == ["a", "c"]


def _doc():
    return {"experiment": "grasp", "method": "afim", "samples": 10, "seed": 3, "rows": 20,
            "complete": False, "git_sha": ["0123456789abcdef"], "drake_version": ["1.51.1"],
            "success_criteria": {"force_ss_error_n": {"max": 0.2}, "slipped": {"equals": False}},
            "controllers": {"afim": {"n": 10, "successes": 7, "success_rate": 0.7,
                                     "success_ci95": [0.39, 0.89],
                                     "status": {"ok": 9, "error": 1}}},
            "by_quartile": {"x": {"edges": [1.0, 3.0, 5.0, 7.0, 8.0], "runs": [2, 2, 2, 2],
                                  "success_rate": [1.0, 1.0, 1.0, 0.0]}},
            "near_bound": {"afim": 2}}


def test_sweep_block_states_the_code_the_criterion_and_the_rates():
    text = docs_sweeps.sweep_block(_doc(), "sweeps/g.yaml")
    assert "--samples 10` (seed 3; 20 rows, not complete, written by commit 0123456" in text
    assert "`force_ss_error_n` at most 0.2; `slipped` equal to false" in text
    assert "| `afim` (AFIM) | 10 | 70.0% (7) | [39.0%, 89.0%] | 1 | 2 |" in text
    assert "| `x` | 100.0% of 2 [1, 3] | 100.0% of 2 [3, 5] | 100.0% of 2 [5, 7] | " \
           "0.0% of 2 [7, 8] |" in text


@pytest.mark.parametrize("name", sorted(p.stem for p in (ROOT / "docs/sweeps").glob("*.json")))
def test_sweeps_md_block_is_what_the_generator_writes(monkeypatch, name):
    monkeypatch.chdir(ROOT)
    text = docs_sweeps.SWEEPS_MD.read_text()
    assert f"<!-- generated:sweep_{name} -->" in text
    assert apply_blocks(text, docs_sweeps.sweep_blocks()) == text


def _sweep_folder(tmp_path, missing=()):
    """A 3-sample, 2-law grasp sweep's folder whose rows lack ``missing``
    ((sample_id, controller) pairs)."""
    spec = {"experiment": "grasp", "controllers": ["afim", "imc"], "samples": 3, "seed": 1,
            "parameters": {"object.mass": {"uniform": [0.05, 0.3]}},
            "success": {"force_ss_error_n": {"max": 0.2}}}
    (tmp_path / "spec.yaml").write_text(yaml.safe_dump(spec))
    rows = [{"sample_id": i, "controller": c, "status": "ok", "object.mass": 0.1 + 0.05 * i,
             "force_ss_error_n": 0.1 * i, "success": 0.1 * i <= 0.2, "wall_s": 1.0,
             "git_sha": "abc1234", "drake_version": "1.51.1"}
            for i in range(3) for c in ("afim", "imc") if (i, c) not in missing]
    (tmp_path / "results").mkdir()
    pq.write_table(pa.Table.from_pylist(rows), tmp_path / "results" / "part-000000.parquet")
    return tmp_path


def test_first_samples_entry_is_the_shorter_sweeps(tmp_path):
    out = _sweep_folder(tmp_path, missing={(2, "imc")})
    doc = docs_sweeps.collect_sweep(out, first=2)
    assert (doc["samples"], doc["of_samples"], doc["rows"], doc["complete"]) == (2, 3, 4, True)
    assert doc["controllers"]["afim"]["n"] == 2 and doc["run_s"] == 4.0
    assert "; the first 2 samples of a `--samples 3` sweep" in docs_sweeps.sweep_block(doc, "g")


@pytest.mark.parametrize("first, says", [(3, "has 5 of the 6 rows"), (4, "1 to the sweep's samples, 3"),
                                         (0, "1 to the sweep's samples")])
def test_first_samples_refuses_what_the_folder_does_not_hold(tmp_path, first, says):
    out = _sweep_folder(tmp_path, missing={(2, "imc")})
    with pytest.raises(ValueError, match=f"--first: {first} .*{says}"):
        docs_sweeps.write_sweep(out, "g", docs=tmp_path / "docs", first=first)
    assert not (tmp_path / "docs").exists()


def test_docs_cli_refuses_a_first_beyond_the_sweep_in_one_line(tmp_path, capsys):
    out = _sweep_folder(tmp_path)
    with pytest.raises(SystemExit) as e:
        main(["sweep", str(out), "g", "--first", "4"])
    assert e.value.code == 2
    assert capsys.readouterr().err.strip().splitlines()[-1].endswith(
        "--first: 4 (allowed: 1 to the sweep's samples, 3)")

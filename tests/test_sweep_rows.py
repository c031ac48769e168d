"""Rows and part files without a cluster: a run that stopped early is a
result (status ok, success evaluated, message kept), a worker's Python
error a one-line error row, parts are written every N rows and renamed
into place, and parts whose columns are null in one and typed in another
read back as one table."""
import pytest
from sweep_util import joints_spec

from figure_capture import capture_saves
from bh_drake.sweep import task
from bh_drake.sweep.results import (
    PartWriter,
    cell,
    columns,
    schema,
    crashed_outcome,
    done_pairs,
    load_results,
    make_row,
    part_paths,
    results_dir,
)
from bh_drake.sweep.sampling import draw_samples
from bh_drake.sweep.spec import parse_spec

GRASP = {"experiment": "grasp", "controllers": ["afim", "imc"], "samples": 2, "seed": 1,
         "parameters": {"object.mass": {"uniform": [0.05, 0.3]}},
         "success": {"force_ss_error_n": {"max": 0.2}, "object_dropped": {"equals": False}}}


def _outcome(status="ok", ok=True, message="", **values):
    return {"status": status, "ok": ok, "message": message, "wall_s": 1.5, "values": values,
            "versions": {"bh_drake_version": "9", "drake_version": "1.51.1", "git_sha": "abc"}}


def test_a_run_that_stopped_early_is_a_result():
    spec = parse_spec(GRASP)
    sample = draw_samples(spec)[0]
    dropped = make_row(spec, sample, "imc", _outcome(
        ok=False, message="object dropped (25.0 mm from rest) at t=1.2 s",
        force_ss_error_n=0.1, object_dropped=True))
    assert dropped["status"] == "ok" and dropped["success"] is False
    assert dropped["message"].startswith("object dropped") and dropped["object_dropped"] == 1.0
    held = make_row(spec, sample, "afim", _outcome(force_ss_error_n=0.05, object_dropped=False))
    assert held["success"] is True and held["force_ss_error_n"] == 0.05
    assert list(held) == columns(spec)
    assert held["object.mass"] == sample.params["object.mass"] and held["git_sha"] == "abc"
    # a metric the run does not report is null; it fails any bound on it
    assert held["min_friction_margin_n"] is None


def test_error_and_crashed_rows():
    spec = parse_spec(GRASP)
    sample = draw_samples(spec)[1]
    err = make_row(spec, sample, "afim", _outcome("error", False, "RuntimeError: boom"))
    assert err["status"] == "error" and err["success"] is False
    assert err["force_ss_error_n"] is None
    crashed = make_row(spec, sample, "imc", crashed_outcome(2, task.versions()))
    assert crashed["status"] == "crashed" and "3 attempts" in crashed["message"]
    assert crashed["wall_s"] is None and crashed["drake_version"]


def test_run_task_turns_an_exception_into_one_line(monkeypatch):
    import bh_drake.experiments.table as table

    def boom(*args, **kwargs):
        raise ValueError("bad thing\nsecond line")
    monkeypatch.setattr(table, "run_plain", boom)
    out = task.run_task("joints", {"joints": {"controllers": []}}, "hosm")
    assert out["status"] == "error" and out["message"] == "ValueError: bad thing"
    assert out["wall_s"] >= 0 and out["values"] == {}


def test_cells():
    import numpy as np
    assert cell(np.float64(0.25)) == 0.25 and type(cell(np.float64(0.25))) is float
    assert cell(np.bool_(True)) == 1.0 and cell(False) == 0.0 and cell(3) == 3.0
    assert cell(None) is None and cell([1, 2]) is None and cell("x") is None


def test_parts_every_n_rows_renamed_into_place(tmp_path):
    spec = parse_spec(joints_spec())
    samples = draw_samples(spec)
    writer = PartWriter(tmp_path, schema(spec), flush_rows=3, flush_s=1e9)
    # 4 samples x 2 controllers = 8 rows; the first part holds ctc's only, whose
    # final_error_rad is null: the column is typed by the schema, not by the values
    for c, values in (("ctc", {}), ("hosm", {"final_error_rad": 1e-4})):
        for s in samples:
            writer.add(make_row(spec, s, c, _outcome(**values)))
    assert len(part_paths(tmp_path)) == 2 and writer.rows and writer.written == 6
    writer.flush()
    assert [p.name for p in part_paths(tmp_path)] == \
        ["part-000000.parquet", "part-000001.parquet", "part-000002.parquet"]
    assert not list(results_dir(tmp_path).glob(".*"))          # no temporary left
    df = load_results(tmp_path)
    assert len(df) == 8 and len(done_pairs(tmp_path)) == 8
    # one float column, and every part has the same schema, so any Parquet
    # reader takes the folder
    assert df["final_error_rad"].dtype.kind == "f"
    assert df[df["controller"] == "ctc"]["final_error_rad"].isna().all()
    import pandas as pd
    assert len(pd.read_parquet(results_dir(tmp_path))) == 8
    # a new writer (a resumed sweep) continues the numbering
    again = PartWriter(tmp_path, schema(spec), flush_rows=1)
    again.add(make_row(spec, samples[0], "x", _outcome()))
    assert part_paths(tmp_path)[-1].name == "part-000003.parquet"


def test_time_based_flush(tmp_path, monkeypatch):
    import bh_drake.sweep.results as results
    spec = parse_spec(joints_spec())
    s = draw_samples(spec)[0]
    clock = [100.0]
    monkeypatch.setattr(results.time, "monotonic", lambda: clock[0])
    writer = PartWriter(tmp_path, schema(spec), flush_rows=20, flush_s=30.0)
    writer.add(make_row(spec, s, "hosm", _outcome()))
    writer.maybe_flush()
    assert part_paths(tmp_path) == []
    clock[0] += 30.0
    writer.maybe_flush()
    assert len(part_paths(tmp_path)) == 1


@pytest.mark.parametrize("name", ["hosm", "ctc"])
def test_with_controller_sets_only_that_controller(name):
    from bh_drake.config import to_dict
    from bh_drake.load import load_config
    cfg = to_dict(load_config())
    changed = task.with_controller("joints", cfg, name)
    assert changed["joints"]["controllers"] == [name]
    assert cfg["joints"]["controllers"] == ["hosm", "smc", "ctc"]      # not modified


def test_report_of_a_sweep_with_no_rows_yet(tmp_path):
    from bh_drake.sweep.report import build_report
    from bh_drake.sweep.spec import dump_spec
    dump_spec(parse_spec(joints_spec()), tmp_path / "spec.yaml")
    doc = build_report(tmp_path)
    assert doc["rows"] == 0 and doc["expected_rows"] == 8 and not doc["complete"]
    assert doc["controllers"]["hosm"]["n"] == 0
    assert (tmp_path / "figures" / "robustness_map_hosm.png").is_file()
    assert list(load_results(tmp_path).columns) == columns(parse_spec(joints_spec()))


@pytest.mark.parametrize("lo, hi, least", [(0.55, 1.8, 4), (1.4e5, 7.5e6, 4)])
def test_log_axes_label_ticks_inside_the_data(lo, hi, least):
    """A loguniform parameter's figure labels several ticks within the drawn
    range, over a sub-decade range too (matplotlib's default labelled one)."""
    import numpy as np
    from matplotlib.figure import Figure

    from bh_drake.sweep.figures import _log_ticks
    ax = Figure().subplots()
    x = np.geomspace(lo, hi, 8)
    ax.plot(x, np.ones_like(x))
    ax.set_xscale("log")
    _log_ticks(ax, x)
    ax.figure.canvas.draw()
    inside = [t for t in ax.xaxis.get_majorticklocs() if lo <= t <= hi]
    labels = [t.get_text() for t in ax.get_xticklabels() if t.get_text()]
    assert len(inside) >= least
    assert len(labels) >= least


def _synthetic_sweep(tmp_path, samples=4):
    """A joints sweep's report from made-up rows: hosm succeeds, ctc never does."""
    from bh_drake.sweep.report import build_report
    from bh_drake.sweep.spec import dump_spec
    spec = parse_spec(joints_spec(samples=samples))
    dump_spec(spec, tmp_path / "spec.yaml")
    writer = PartWriter(tmp_path, schema(spec), flush_rows=1000)
    for s in draw_samples(spec):
        for c, err in (("hosm", 1e-4), ("ctc", 1e-2)):
            writer.add(make_row(spec, s, c, _outcome(final_error_rad=err, torque_tv=1.0)))
    writer.flush()
    return build_report(tmp_path)


def test_summary_names_successes_and_rate(tmp_path):
    from bh_drake.sweep.report import format_summary
    text = format_summary(_synthetic_sweep(tmp_path))
    header = text.splitlines()[1].split()
    assert header[:4] == ["controller", "n", "successes", "rate"] and "ok" not in header
    hosm = next(line for line in text.splitlines() if line.startswith("hosm")).split()
    assert hosm[1:4] == ["16", "16", "1.000"]


@pytest.mark.parametrize("rate, color", [(0.0, "w"), (0.5, "k"), (1.0, "w"), (0.75, "k")])
def test_robustness_map_text_reads_on_its_cell(rate, color):
    from matplotlib import colormaps
    from bh_drake.sweep.figures import text_color
    assert text_color(colormaps["RdYlGn"](rate)) == color
    assert text_color((1.0, 1.0, 1.0, 1.0)) == "k" and text_color((0, 0, 0, 1)) == "w"


def test_metric_box_plot_draws_the_success_bound(tmp_path, monkeypatch):
    import bh_drake.sweep.figures as figures
    drawn = capture_saves(monkeypatch, figures, "_save")
    _synthetic_sweep(tmp_path, samples=1)
    ax = drawn["metric_final_error_rad.png"].axes[0]
    bound = [line for line in ax.lines if line.get_label().startswith("success: <=")]
    assert len(bound) == 1 and bound[0].get_ydata()[0] == 1e-3
    assert not [line for line in drawn["metric_torque_tv.png"].axes[0].lines
                if line.get_label().startswith("success")]
    ax = drawn["robustness_map_ctc.png"].axes[0]       # 0/1 on dark red: white text
    assert {t.get_color() for t in ax.texts} == {"w"}

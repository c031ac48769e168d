"""The numbers a user reads come from the code: README's generated blocks and
docs/config.md are what the generator writes from docs/results.json and the
config's dataclasses (docs/results.json itself is compared with a fresh run
by `make docs-check`, a CI step)."""
import json
import re
import subprocess
import time
from pathlib import Path

import pytest

from bh_drake import bench, config_doc, docs, docs_tuning
from bh_drake.hands import hand

import doc_numbers

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture
def in_repo(monkeypatch):
    monkeypatch.chdir(ROOT)


def test_readme_blocks_are_what_the_generator_writes(in_repo):
    results = json.loads(docs.RESULTS.read_text())
    tuning = docs_tuning.load_tuning()
    assert docs.README.read_text() == docs.apply_blocks(
        docs.README.read_text(), docs.blocks(results, tuning, docs.load_sweeps()))


def test_tuning_md_is_what_the_generator_writes_from_docs_tuning_json(in_repo):
    tuning = docs_tuning.load_tuning()
    assert docs_tuning.TUNING_MD.read_text() == docs_tuning.tuning_md(tuning)
    for key, entry in tuning.items():          # every study quoted has its held-out rates
        assert entry["heldout"]["default"] is not None, key


def test_config_md_is_current(in_repo):
    assert docs.CONFIG_MD.read_text() == config_doc.markdown()


def test_a_changed_number_makes_the_check_fail(in_repo, tmp_path):
    results = json.loads(docs.RESULTS.read_text())
    results["grasp"]["controllers"]["afim"]["force_ss_error_n"] += 1.0
    text = docs.apply_blocks(docs.README.read_text(), docs.blocks(results))
    assert text != docs.README.read_text()


def test_readme_is_a_users_document(in_repo):
    text = docs.README.read_text()
    assert len(text.splitlines()) <= 200
    assert "make run" in "\n".join(text.splitlines()[:5])
    # Outside the generated blocks no result is quoted: no decimal number in prose.
    outside = re.sub(r"<!-- generated:(\w+) -->.*?<!-- end generated:\1 -->", "", text,
                     flags=re.S)
    prose = "\n".join(line for line in outside.splitlines()
                      if not line.startswith("    ") and "python" not in line.lower())
    assert not re.findall(r"(?<![\w.])\d+\.\d+(?![\w.])", prose)


def test_performance_md_is_a_table_per_bench_json(in_repo):
    assert docs.PERFORMANCE_MD.read_text() == docs.performance_md()
    benches = docs.bench_docs()
    assert benches, "docs/bench/ holds at least one bench.json"
    text = docs.PERFORMANCE_MD.read_text()
    # One section per bench, named by its time and commit, newest first.
    titles = [line[3:] for line in text.splitlines() if line.startswith("## 20")]
    assert titles == [docs.bench_title(b["measured"]) for b in benches]
    assert titles == sorted(titles, reverse=True)
    assert all(re.fullmatch(r"20\d\d-\d\d-\d\d \d\d:\d\d UTC, [0-9a-f]{7}(-dirty)?", t)
               for t in titles)
    assert "pipeline.python_us_per_step" in text
    for path, title in ((docs.AB_STEP, "## What the last change saved, paired"),
                        (docs.CALL_COST, "## What a call into Python costs"),
                        (docs.CALL_TIMES, "## What each call into Python takes, in the step"),
                        (docs.FRICTION, "## Friction while a fingertip slides")):
        assert (title in text) == path.exists(), title
    if docs.PROFILE.exists():
        assert "## Where a step goes, by phase" in text


def _friction_doc(uses_default, uses_fast):
    """A friction_regimes.json of two grasped samples and one refused."""
    def preset(uses):
        bands = [{"slip_mm_s": [lo, hi], "rows": 5, "median_use": u, "p90_use": u}
                 for (lo, hi), u in zip(((0.0, 0.2), (0.2, 1.0), (1.0, 3.0), (3.0, None)),
                                        uses)]
        return {"bands": bands, "samples": [
            {"sample_id": 1, "max_slip_mm_s": 2.5, "max_use": uses[2], "min_margin_n": 0.1},
            {"sample_id": 2, "max_slip_mm_s": 4.5, "max_use": uses[3], "min_margin_n": 0.1},
            {"sample_id": 3, "error": "invalid config: refused"}]}
    return {"spec": "sweeps/grasp_robustness.yaml", "shape": "box", "samples_drawn": 8,
            "window_s": 0.6, "every_s": 0.01, "in_contact_n": 0.5,
            "presets": {"default": preset(uses_default), "fast": preset(uses_fast)}}


def test_friction_md_counts_the_grasps_that_reached_the_cone():
    doc = _friction_doc((0.1, 0.3, 0.57, 0.999), (0.2, 0.96, 1.0, 1.0))
    text = "\n".join(docs.friction_md(doc))
    assert "(2 grasped, 1 refused by the planner)" in text
    assert "| 1 to 3 | 5 | 0.57 | 0.57 | 5 | 1 | 1 |" in text
    assert "uses 0.57 of it" in text
    assert "in 2 of 2 on the fast preset and 1 of 2 on the default" in text
    assert "fastest slip 2.5 to 4.5 mm/s" in text


def test_hands_md_is_what_its_json_renders(in_repo):
    """docs/hands.md's BH8-280 table is benchmarks/bh8_280_claims.py's JSON, and a
    changed number in it changes the page."""
    doc = json.loads((docs.HAND_CLAIMS / "bh8_280_claims.json").read_text())
    text, block = docs.HANDS_MD.read_text(), hand("bh8_280").claims_block
    assert text == docs.apply_blocks(text, {"bh8_280_claims": block(doc)})
    doc["bh8_280"]["joints"]["hosm"]["final_error_rad"] *= 2
    assert block(doc) not in text


def test_a_bench_json_without_its_time_and_commit_is_refused(tmp_path):
    (tmp_path / "2026-01-01.json").write_text(json.dumps({"machine": {}}))
    with pytest.raises(ValueError, match="'measured'"):
        docs.bench_docs(tmp_path)


def test_bench_records_when_and_on_which_commit_it_ran(in_repo):
    m = bench.measured()
    head = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True).stdout
    assert m["git_sha"].startswith(head.strip()) and len(head.strip()) == 40
    assert abs(time.mktime(time.strptime(m["utc"], "%Y-%m-%dT%H:%M:%SZ")) - time.mktime(
        time.gmtime())) < 3600
    assert docs.bench_title(m).endswith(head.strip()[:7] + "-dirty" * m["git_sha"].endswith(
        "-dirty"))


HAND_WRITTEN = sorted(set(Path(ROOT / "docs").glob("*.md")) - {
    ROOT / docs.PERFORMANCE_MD, ROOT / docs_tuning.TUNING_MD, ROOT / "docs/config.md"})


@pytest.mark.parametrize("page", HAND_WRITTEN, ids=lambda p: p.name)
def test_hand_written_docs_quote_no_result(page):
    """A decimal in a hand-written page's prose is a parameter (tests/doc_numbers.py):
    results live in generated blocks."""
    assert doc_numbers.typed_results(page) == []


def test_the_doc_number_rule_catches_a_typed_result(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("AFIM ends 0.2131 N off F_d (2.7e-4 rad).\n"
                    "`--set grasp.desired_force=0.2131` and a lift of 0.02 m.\n"
                    "<!-- generated:x -->\n0.2131\n<!-- end generated:x -->\n")
    assert doc_numbers.typed_results(page) == ["page.md:1: 0.2131", "page.md:1: 2.7e-4"]


def test_every_figure_in_docs_is_shown_in_a_doc(in_repo):
    """A figure written into docs/ and shown nowhere is dead weight or a lost result."""
    pages = [docs.README, *Path("docs").glob("*.md")]
    shown = {(page.parent / m).resolve() for page in pages
             for m in re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", page.read_text())}
    written = {p.resolve() for p in Path("docs").rglob("*.png")}
    assert sorted(map(str, written - shown)) == []
    assert sorted(map(str, shown - written)) == []


def test_the_chatter_row_judges_each_law_against_smc_within_the_budget():
    def point(err):
        return {"final_error_rad": err}
    best = {"smc": point(1e-2), "hosm": point(1e-3), "hosm_fixed": None, "hosm_qc": point(5e-2)}
    row = docs._gains_row({"gains": {"best_within_budget": best, "tv_budget": 1000.0}})
    assert "holds for `hosm`;" in row
    assert "does not hold for `hosm_fixed`, `hosm_qc`" in row
    assert "hosm_fixed none" in row


def _summary(experiment, controller, k):
    return {"experiment": experiment, "controller": controller, "objective": "success_rate",
            "budget": {"trials": 2, "samples": 2}, "trials": {"complete": 2},
            "trials_to_95": 1, "default_gains": {"manipulation.k": 20.0},
            "search": {"manipulation.k": {"uniform": [5.0, 200.0]}},
            "best": {"gains": {"manipulation.k": k}, "objective": 0.5}, "heldout": {}}


def test_collecting_a_rerun_study_replaces_its_entry_and_keeps_the_others(tmp_path):
    path = tmp_path / "tuning.json"
    path.write_text(json.dumps({"joints/hosm": {"kept": True},
                                "manipulate/ctc": {"old": True}}))
    study = tmp_path / "study"
    study.mkdir()
    (study / "summary.json").write_text(json.dumps(_summary("manipulate", "ctc", 199.0)))
    docs_tuning.write_tuning([study], path)
    written = json.loads(path.read_text())
    assert written["joints/hosm"] == {"kept": True}
    assert written["manipulate/ctc"]["tuned_gains"] == {"manipulation.k": 199.0}
    assert written["manipulate/ctc"]["search"] == {"manipulation.k": {"uniform": [5.0, 200.0]}}
    assert "success" not in written["manipulate/ctc"]


def test_a_collected_study_records_its_criterion_and_its_ties(tmp_path):
    import pandas as pd
    study = tmp_path / "study"
    study.mkdir()
    summary = _summary("manipulate", "ctc", 199.0)
    (study / "summary.json").write_text(json.dumps(summary))
    (study / "spec.yaml").write_text("success:\n  pos_final_mm: {max: 1.0}\n")
    best = summary["best"]["objective"]
    pd.DataFrame({"state": ["COMPLETE"] * 4, "feasible": [True, True, False, True],
                  "objective": [best, best, best, 0.1],
                  "manipulation.k": [30.0, 199.0, 5.0, 100.0]}).to_parquet(study / "trials.parquet")
    (study / "heldout" / "tuned").mkdir(parents=True)
    (study / "heldout" / "tuned" / "summary.json").write_text(json.dumps({"controllers": {
        "ctc": {"metrics": {"pos_final_mm": {"median": 0.25, "p95": 0.75, "p5": 0.1},
                            "peak_torque_nm": {"median": 1.0, "p95": 2.0}}}}}))
    entry = docs_tuning.collect_tuning([study], tmp_path)["manipulate/ctc"]
    assert entry["success"] == {"pos_final_mm": {"max": 1.0}} and entry["tied_trials"] == 2
    # the bounded metric's held-out median and p95, not an unbounded one's
    assert entry["heldout"]["tuned_metrics"] == {"pos_final_mm": {"median": 0.25, "p95": 0.75}}
    assert "`ctc` `pos_final_mm` 0.25 (0.75)" in docs_tuning.tuning_md({"manipulate/ctc": entry})
    assert entry["tied_spans"] == {"manipulation.k": [30.0, 199.0]}   # the infeasible tie not
    assert "2 trials tie at the best score on the study's draws, over `k` 30-199;" \
        in docs_tuning.tuning_md({"manipulate/ctc": entry})


@pytest.mark.parametrize("k, said", [(199.0, "`k` at the upper end (200)"),
                                     (5.5, "`k` at the lower end (5)"), (192.0, "`k` at the upper end (200)"), (100.0, "")])
def test_a_tuned_gain_at_its_searched_range_end_is_said(k, said):
    entry = docs_tuning.study_entry(_summary("manipulate", "ctc", k))
    assert docs_tuning.at_edge(entry) == said
    assert docs_tuning.at_edge({"tuned_gains": {"a.k": 1.0}}) == "not recorded"


def test_the_docs_check_takes_a_hosts_last_bits_and_nothing_more():
    """make docs-check compares the run with docs/results.json number by number
    within docs.CHECK_RTOL (another CPU's last bits), everything else exactly."""
    stored = {"grasp": {"afim": {"force_ss_error_n": 0.0033181160678015, "dropped": False,
                                 "rows": [1.0, float("nan")], "status": "ok"}}}
    same = json.loads(json.dumps(stored))
    same["grasp"]["afim"]["force_ss_error_n"] *= 1 + 1e-13       # two hosts' grasps
    assert docs.differences(stored, same) == []
    moved = json.loads(json.dumps(stored))
    moved["grasp"]["afim"]["force_ss_error_n"] *= 1 + 1e-6
    assert [d.split(":")[0] for d in docs.differences(stored, moved)] == \
        ["/grasp/afim/force_ss_error_n"]
    for key, value in (("dropped", True), ("status", "stopped"), ("rows", [1.0])):
        other = json.loads(json.dumps(stored))
        other["grasp"]["afim"][key] = value
        assert docs.differences(stored, other), key
    other = json.loads(json.dumps(stored))
    del other["grasp"]["afim"]["status"]
    assert "missing" in docs.differences(stored, other)[0]


def test_the_allegros_table_is_what_its_json_renders(in_repo):
    doc = json.loads((docs.HAND_CLAIMS / "allegro_claims.json").read_text())
    text, block = docs.HANDS_MD.read_text(), hand("allegro").claims_block
    assert text == docs.apply_blocks(text, {"allegro_claims": block(doc)})
    doc["joints"]["smc"]["final_error_rad"] *= 2
    assert block(doc) not in text


def test_a_hand_s_studies_are_their_own_comparison(tmp_path):
    """A study on a hand's preset (its spec's config) is collected under
    CONFIG/EXPERIMENT/LAW and shown in a section of its own, beside the
    default hand's comparison of the same experiment, not in it."""
    study = tmp_path / "study"
    study.mkdir()
    summary = dict(_summary("grasp", "afim", 199.0), config="fourhand")
    (study / "summary.json").write_text(json.dumps(summary))
    tuning = docs_tuning.collect_tuning([study], tmp_path)
    assert list(tuning) == ["fourhand/grasp/afim"] and tuning["fourhand/grasp/afim"]["config"] \
        == "fourhand"
    assert docs_tuning.hand_configs(tuning, tmp_path / "none") == ["fourhand"]
    md = docs_tuning.tuning_md(tuning)
    default, hand_part = md.split("## joints on `--config fourhand`")
    assert "Not run yet: `sweeps/tune/grasp_*.yaml`" in default
    assert "| `afim` | 2 x 2 |" in hand_part and "| `afim`" not in default
    assert "Not run yet: `sweeps/tune/fourhand_joints_*.yaml`" in hand_part
    specs = tmp_path / "specs"
    specs.mkdir()
    (specs / "fourhand_joints_ctc.yaml").write_text("experiment: joints\nconfig: fourhand\n")
    (specs / "loop_afim.yaml").write_text("experiment: grasp\nconfig: lcm_preset\n")
    assert docs_tuning.hand_configs({}, specs) == ["fourhand"]     # not the loop's config

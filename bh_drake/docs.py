"""The numbers a user reads, generated: README's result blocks, docs/*.png and
docs/config.md, from the run ``make docs`` makes (its metrics in
docs/results.json) and from the config's dataclasses.

    python -m bh_drake.docs collect RUN_DIR [--check]   # RUN_DIR of `bh-drake run` (+ studies/)
    python -m bh_drake.docs render [--check]            # README blocks, docs/config.md
    python -m bh_drake.docs tuning DIR...               # docs/tuning.json (bh_drake.docs_tuning)

``collect`` writes docs/results.json and copies the run's figures into docs/
(with ``--check`` it writes nothing and exits 1 if the run's numbers differ
from the file's: ``make docs-check``, the CI step that the file is current);
``render`` rewrites the blocks between ``<!-- generated:NAME -->`` and
``<!-- end generated:NAME -->`` in README.md and writes docs/config.md; with
``--check`` it writes nothing and exits 1 naming what differs. Every number is
printed with the console tables' format (bh_drake.report.format_value), so
README quotes them to the digits ``make run`` shows.
"""
from __future__ import annotations

import argparse
import json
import math
import re
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

from . import config_doc, report
from .docs_sweeps import SWEEPS_MD, load_sweeps, sweep_blocks, write_sweep
from .docs_tuning import TUNING_MD, load_tuning, tuned_cell, tuning_md, write_tuning
from .hand_interface.table import unchecked_hands
from .hardware.report import hardware_blocks, write_loop_tune

RESULTS = Path("docs/results.json")
# make docs-check: a number may differ from the file's by this much. The runs
# are bit for bit on one host; between CPUs numpy's vectorised maths and the
# solvers' sums move the last bits (1e-13 relative between two hosts' grasps), and
# README's blocks print 4 significant digits.
CHECK_RTOL, CHECK_ATOL = 1e-9, 1e-12
README = Path("README.md")
CONFIG_MD = Path("docs/config.md")
PERFORMANCE_MD = Path("docs/performance.md")
HARDWARE_MD = Path("docs/hardware.md")   # its blocks from docs/hardware/*.json
BENCHES = Path("docs/bench")          # one bench.json per machine and day: NAME.json
PROFILE = BENCHES / "profile_step.json"   # benchmarks/profile_step.py's output
AB_STEP = BENCHES / "ab_step.json"         # benchmarks/ab_step.py's output
CALL_COST = BENCHES / "callback_cost.json"  # benchmarks/callback_cost.py's output
CALL_TIMES = BENCHES / "callback_times.json"  # benchmarks/callback_times.py's output
FRICTION = BENCHES / "friction_regimes.json"  # benchmarks/friction_regimes.py's output
# The run's figures the README shows (experiment folder, file).
FIGURES = (("joints", "fig3_joint_q2_sp1.png"), ("joints", "fig4_joint_q3_sp2.png"),
           ("joints", "fig5_f3_torque_smc_vs_hosm.png"),
           ("grasp", "fig8_normal_forces_afim_vs_imc.png"),
           ("manipulate", "fig6_object_position_error.png"),
           ("manipulate", "fig7_object_orientation_error.png"),
           ("pipeline", "pipeline_overview.png"))
EXPERIMENTS = ("joints", "grasp", "manipulate")


def collect(run_dir: Path, docs: Path = Path("docs")) -> dict:
    """docs/results.json from ``bh-drake run``'s RUN_DIR (and the joint studies
    in RUN_DIR/studies, if there): each experiment's metrics by controller,
    both presets, the pipeline's phases, the studies; the figures copied."""
    run = json.loads((run_dir / "metrics.json").read_text())
    results = {name: {"controllers": run[name]["controllers"], "status": run[name]["status"]}
               for name in EXPERIMENTS}
    results["pipeline"] = run["pipeline"]["controllers"]["hosm+afim"]
    results["paper"] = {name: {"controllers": run["paper"][name]["controllers"],
                               "status": run["paper"][name]["status"]} for name in EXPERIMENTS}
    studies = run_dir / "studies"
    for study, file in (("envelope", "envelope.json"), ("gains", "gain_study.json")):
        path = studies / file
        if path.exists():
            results[study] = json.loads(path.read_text())
    docs.mkdir(parents=True, exist_ok=True)
    for folder, name in FIGURES:
        src = run_dir / folder / name
        if src.exists():
            shutil.copyfile(src, docs / name)
    for name in ("fig_envelope_final_error.png", "fig_gain_study.png"):
        if (studies / name).exists():
            shutil.copyfile(studies / name, docs / name)
    return results


def v(x) -> str:
    """A number as the console tables print it."""
    return report.format_value(x)


def _m(results, experiment, controller, metric):
    return v(results[experiment]["controllers"][controller][metric])


def tour_block(r: dict) -> str:
    j, g, m = "joints", "grasp", "manipulate"
    return "\n".join([
        "| | |", "|---|---|",
        "| ![Fig 3](docs/fig3_joint_q2_sp1.png) | ![Fig 5](docs/fig5_f3_torque_smc_vs_hosm.png) |",
        f"| Figs 3-4: joints from rest to the paper's targets under 1.3x model mass and a sine "
        f"torque disturbance. `final_error_rad`: HOSM {_m(r, j, 'hosm', 'final_error_rad')}, "
        f"SMC {_m(r, j, 'smc', 'final_error_rad')}, CTC (same poles) "
        f"{_m(r, j, 'ctc', 'final_error_rad')}; `settling_time_s`: HOSM "
        f"{_m(r, j, 'hosm', 'settling_time_s')}. "
        f"| Fig 5: F3's torque. `torque_tv` (N m/s): SMC {_m(r, j, 'smc', 'torque_tv')}, "
        f"HOSM at the same robust-term amplitude {_m(r, j, 'hosm', 'torque_tv')}. |",
        "| ![Fig 8](docs/fig8_normal_forces_afim_vs_imc.png) | "
        "![Fig 6](docs/fig6_object_position_error.png) |",
        f"| Fig 8: normal forces. `force_ss_error_n`: AFIM {_m(r, g, 'afim', 'force_ss_error_n')}"
        f", fair IMC {_m(r, g, 'imc', 'force_ss_error_n')}, the paper's IMC (`imc_surface`) "
        f"{_m(r, g, 'imc_surface', 'force_ss_error_n')}. The chatter in the shaded band comes "
        f"with the object controller's hold (`grasp.hold_controller`), which takes over while "
        f"the support still bears the box; with `none` it is gone; every grip law has it. "
        f"| Figs 6-7: lifting the box and rolling it. `pos_final_mm` / `ori_final_rad`: HOSM "
        f"{_m(r, m, 'hosm', 'pos_final_mm')} / {_m(r, m, 'hosm', 'ori_final_rad')}, CTC (same "
        f"poles) {_m(r, m, 'ctc', 'pos_final_mm')} / {_m(r, m, 'ctc', 'ori_final_rad')}. |",
        "| ![Fig 4](docs/fig4_joint_q3_sp2.png) | ![Fig 7](docs/fig7_object_orientation_error.png) |",
        "| Fig 4: the same runs as Fig 3, the other fingers' joints. | Fig 7: the same runs as "
        "Fig 6, the orientation error. |",
        *_study_tour(r),
    ])


def _study_tour(r: dict) -> list[str]:
    """The joint studies' figures, where ``make docs`` ran them."""
    if "envelope" not in r or "gains" not in r:
        return []
    worst = {c: max(x for row in grid for x in row)
             for c, grid in r["envelope"]["final_error_rad"].items()}
    best = ", ".join(f"{law} {v(q['final_error_rad']) if q else 'none'}"
                     for law, q in r["gains"]["best_within_budget"].items())
    return ["| ![Envelope](docs/fig_envelope_final_error.png) | "
            "![Gain study](docs/fig_gain_study.png) |",
            f"| The joint envelope (model mass x disturbance frequency): worst "
            f"`final_error_rad` {', '.join(f'{c} {v(x)}' for c, x in worst.items())}. "
            f"| Each law over its robust-term gain: best `final_error_rad` within "
            f"{v(r['gains']['tv_budget'])} N m/s of torque TV: {best}. |"]


def _envelope_row(r: dict) -> str:
    if "envelope" not in r:
        return ""
    env = r["envelope"]
    worst = {c: max(x for row in grid for x in row) for c, grid in env["final_error_rad"].items()}
    n = sum(len(row) for row in env["hosm_meets_targets"])
    met = sum(bool(x) for row in env["hosm_meets_targets"] for x in row)
    text = ", ".join(f"{c} {v(x)}" for c, x in worst.items())
    t = env["targets"]
    return (f"| HOSM tracks joints under model error and disturbance, over a range | the "
            f"joint envelope ({n} points: mass_scale x disturbance frequency), the preset's "
            f"gains | worst `final_error_rad`: {text} | HOSM within both targets "
            f"(`final_error_rad` < {v(t['final_error_rad'])} rad and `torque_tv` at most "
            f"{v(100 * t['tv_share_of_smc'])}% of SMC's) at {met} of {n} points |")


def _gains_row(r: dict) -> str:
    if "gains" not in r:
        return ""
    best = r["gains"]["best_within_budget"]
    text = ", ".join(f"{law} {v(p['final_error_rad']) if p else 'none'}"
                     for law, p in best.items())
    def beats_smc(law):
        p, smc = best.get(law), best.get("smc")
        return p is not None and (smc is None or p["final_error_rad"] < smc["final_error_rad"])
    verdicts = {law: _holds(beats_smc(law)) for law in ("hosm", "hosm_fixed", "hosm_qc")}
    said = "; ".join(f"{verdict} for {', '.join(f'`{law}`' for law in laws)}"
                     for verdict, laws in _grouped(verdicts).items())
    return (f"| HOSM does not chatter (Fig 5) | each law at its best robust-term gain within "
            f"a torque-TV budget of {v(r['gains']['tv_budget'])} N m/s | best "
            f"`final_error_rad`: {text} | {said} (a smaller error than SMC's within the "
            f"budget; `hosm` the default adaptive super-twisting, `hosm_fixed` its fixed "
            f"gain, `hosm_qc` eq. 28 as printed) |")


def _grouped(verdicts: dict) -> dict:
    """{verdict: [law, ...]} in the order the verdicts first appear."""
    grouped = {}
    for law, verdict in verdicts.items():
        grouped.setdefault(verdict, []).append(law)
    return grouped


def _holds(ok: bool) -> str:
    return "holds" if ok else "does not hold"


def _metric(r, experiment, controller, metric):
    return r[experiment]["controllers"][controller][metric]


def _with_tuned(row: str, cell: str) -> str:
    return f"{row} {cell} |" if row else ""


def claims_block(r: dict, tuning: dict | None = None, sweeps: dict | None = None) -> str:
    """The claims table: each claim, what it is compared with, the numbers and
    a verdict computed from them; the last column each law of the comparison
    tuned (docs/tuning.json), held-out success with its interval. ``sweeps``
    ({spec name: docs/sweeps/NAME.json}): the grasp's and the manipulation's
    success over sampled objects beside their nominal verdicts."""
    rows = _claim_rows(r, sweeps or {})
    tuning = tuning or {}
    joints = tuned_cell(tuning, "joints")
    cells = ["each law tuned (held-out success, 95 % interval) |", "---|", joints,
             "as above" if rows[3] else "", "as above (TV-constrained)",
             "as above" if rows[5] else "", tuned_cell(tuning, "grasp", "force_ss_error_n"),
             "not tuned for it", tuned_cell(tuning, "manipulate", "pos_final_mm"), "not tuned"]
    out = [rows[0] + " " + cells[0], rows[1] + cells[1]]
    out += [_with_tuned(row, cell) for row, cell in zip(rows[2:], cells[2:])]
    return "\n".join(row for row in out if row)


def _sweep_rate(sweeps: dict, name: str, laws) -> str:
    """'; over sampled objects (docs/sweeps.md, N samples): law x% [lo, hi], ...'
    from docs/sweeps/NAME.json, or '' without it."""
    doc = sweeps.get(name)
    if not doc:
        return ""
    c = doc["controllers"]
    def rate(law):
        lo, hi = c[law]["success_ci95"]
        return f"{law} {v(100 * c[law]['success_rate'])}% [{v(100 * lo)}, {v(100 * hi)}]"
    rates = ", ".join(rate(law) for law in laws if law in c)
    return f"; success over {doc['samples']} sampled draws (`{name}`, docs/sweeps.md): {rates}"


def _paper_row(r: dict) -> str:
    """The paper preset's row: what its gains give, each run's outcome by name
    (a manipulate run's drop in its grasp phase is the grasp's)."""
    j, g, m, p = "joints", "grasp", "manipulate", r["paper"]
    paper_err = ", ".join(f"{c} {v(p[j]['controllers'][c]['final_error_rad'])}"
                          for c in ("hosm", "smc", "ctc") if c in p[j]["controllers"])
    grasp = "; ".join(
        f"{c}: {s}" if s != "ok" else
        f"{c} holds the box (`force_ss_error_n` {v(p[g]['controllers'][c]['force_ss_error_n'])})"
        for c, s in p[g]["status"].items())
    manipulate = "; ".join(f"{c}: {s}" for c, s in p[m]["status"].items() if s != "ok")
    if manipulate:
        manipulate = (f"; the manipulate runs (their grasp phase is AFIM's with these gains): "
                      f"{manipulate}, in the grasp phase, before any object law runs")
    failed = any(s != "ok" for e in (j, g, m) for s in p[e]["status"].values())
    bad = failed or max(x["final_error_rad"] for x in p[j]["controllers"].values()) > 0.01
    return (f"| the paper's own gains give these results | the `paper` preset | joints "
            f"`final_error_rad`: {paper_err}; grasp: {grasp}{manipulate} | "
            f"{'does not reproduce' if bad else 'reproduces'} |")


def _overshoot_row(over: dict) -> str:
    """Fig 8's overshoot claim: AFIM's force_overshoot_n against the IMCs'."""
    rank = "smallest" if over["afim"] <= min(over.values()) else \
        "largest" if over["afim"] >= max(over.values()) else "middle"
    verdict = "holds" if rank == "smallest" else "does not reproduce"
    return (f"| AFIM reduces the overshoot (Fig 8) | the same runs | `force_overshoot_n`: AFIM "
            f"{v(over['afim'])}, IMC {v(over['imc'])}, `imc_surface` {v(over['imc_surface'])} "
            f"| {verdict} (AFIM's the {rank}) |")


def _claim_rows(r: dict, sweeps: dict) -> list[str]:
    """The claims table's rows without the tuned column (empty strings where
    a study is missing)."""
    j, g, m = "joints", "grasp", "manipulate"
    err = {c: _metric(r, j, c, "final_error_rad") for c in ("hosm", "smc", "ctc")}
    tv = {c: _metric(r, j, c, "torque_tv") for c in ("hosm", "smc", "ctc")}
    laws = ("afim", "imc", "imc_surface")
    fss = {c: _metric(r, g, c, "force_ss_error_n") for c in laws}
    over = {c: _metric(r, g, c, "force_overshoot_n") for c in laws}
    pos = {c: _metric(r, m, c, "pos_final_mm") for c in ("hosm", "ctc")}
    ori = {c: _metric(r, m, c, "ori_final_rad") for c in ("hosm", "ctc")}
    share = tv["hosm"] / tv["smc"]
    rows = [
        "| claim of the paper | compared with | measured here (metric: value) | verdict |",
        "|---|---|---|---|",
        f"| HOSM tracks joints better than CTC and SMC (Figs 3-4) | SMC and CTC at the "
        f"preset's gains (same poles, same robust-term amplitude) | `final_error_rad`: HOSM "
        f"{v(err['hosm'])}, SMC {v(err['smc'])}, CTC {v(err['ctc'])} | "
        f"{_holds(err['hosm'] < min(err['smc'], err['ctc']))} (the smallest error) |",
        _envelope_row(r),
        f"| HOSM chattering eliminated (Fig 5) | SMC at the same amplitude; CTC | `torque_tv` "
        f"(N m/s): HOSM {v(tv['hosm'])}, SMC {v(tv['smc'])}, CTC {v(tv['ctc'])} | "
        f"{'reduced, not eliminated' if share < 1 else 'does not hold'}: HOSM's TV "
        f"{v(100 * share)}% of SMC's, {v(tv['hosm'] / tv['ctc'])} times CTC's |",
        _gains_row(r),
        f"| AFIM holds F_d, IMC does not (Fig 8) | IMC with AFIM's knowledge (`imc`); the "
        f"paper's reading (`imc_surface`); the preset's gains | `force_ss_error_n`: AFIM "
        f"{v(fss['afim'])}, IMC {v(fss['imc'])}, `imc_surface` {v(fss['imc_surface'])} | "
        f"{_holds(fss['afim'] < min(fss['imc'], fss['imc_surface']))} at the nominal object "
        f"(the smallest error){_sweep_rate(sweeps, 'grasp_robustness', laws)} |",
        _overshoot_row(over),
        f"| object HOSM tracks better than CTC (Figs 6-7) | object-space CTC, same grasp model "
        f"and poles, the preset's gains | `pos_final_mm`: HOSM {v(pos['hosm'])}, CTC "
        f"{v(pos['ctc'])}; `ori_final_rad`: HOSM {v(ori['hosm'])}, CTC {v(ori['ctc'])} | "
        f"{_holds(pos['hosm'] < pos['ctc'] and ori['hosm'] < ori['ctc'])} (both errors "
        f"smaller){_sweep_rate(sweeps, 'manipulation_robustness', ('hosm', 'ctc'))} |",
        _paper_row(r),
    ]
    return rows


def blocks(results: dict, tuning: dict | None = None, sweeps: dict | None = None) -> dict:
    return {"tour": tour_block(results), "claims": claims_block(results, tuning, sweeps)}


def apply_blocks(text: str, new: dict) -> str:
    """``text`` with each ``<!-- generated:NAME -->`` ... ``<!-- end generated:NAME -->``
    block's body replaced by ``new[NAME]``; KeyError for a block it lacks."""
    for name, body in new.items():
        pattern = re.compile(rf"(<!-- generated:{name} -->\n).*?(<!-- end generated:{name} -->)",
                             re.S)
        if not pattern.search(text):
            raise KeyError(f"README has no block {name!r}")
        text = pattern.sub(lambda mt: mt.group(1) + body + "\n" + mt.group(2), text)
    return text


# (label, path in bench.json, unit) of each row of a performance table.
BENCH_ROWS = (
    ("Python loop of 1e6 iterations (machine speed)", "machine.python_loop_1e6_s", "s"),
    ("small numpy call (machine speed)", "machine.numpy_small_call_us", "us"),
    ("load average, 1 min", "machine.load_average_1min", ""),
    ("plant step, pipeline", "pipeline.plant_step_us", "us"),
    ("Python per step, pipeline", "pipeline.python_us_per_step", "us"),
    ("pipeline wall / torque-replay floor", "pipeline.ratio_to_floor", ""),
    ("Python per step, pipeline, paired with its floor (CPU)",
     "pipeline.phases.whole.python_us_per_step", "us"),
    ("pipeline / floor, paired (CPU)", "pipeline.phases.whole.ratio_to_floor", ""),
    ("Python per step, approach, paired", "pipeline.phases.approach.python_us_per_step", "us"),
    ("Python per step, grasp, paired", "pipeline.phases.grasp.python_us_per_step", "us"),
    ("Python per step, hold, paired", "pipeline.phases.hold.python_us_per_step", "us"),
    ("Python per step, manipulation, paired", "pipeline.phases.manipulate.python_us_per_step",
     "us"),
    ("joints HOSM controller per step", "joints.rows.hosm.controller_us_per_step", "us"),
    ("joints HOSM wall / floor", "joints.rows.hosm.ratio_to_floor", ""),
    ("joints HOSM / floor, paired (CPU)", "joints.rows.hosm.paired.ratio_to_floor", ""),
    ("joints HOSM controller per step, paired", "joints.rows.hosm.paired.controller_us_per_step",
     "us"),
    ("joints SMC wall / floor", "joints.rows.smc.ratio_to_floor", ""),
    ("joints SMC / floor, paired (CPU)", "joints.rows.smc.paired.ratio_to_floor", ""),
    ("fast preset speed-up (grasp)", "fast.speedup", ""),
    ("fast preset speed-up at a 2 ms step (grasp)", "fast.speedup_2ms", ""),
    ("fast preset success agreement", "fast.success_agreement", ""),
    ("fast preset success agreement, AFIM's samples", "fast.success_agreement_by_controller.afim",
     ""),
    ("sweep samples per minute, 2 workers", "sweep.samples_per_minute.2", ""),
    ("compiled kernels, first call, empty cache", "compile.cold_s", "s"),
    ("compiled kernels, first call, from the cache", "compile.warm_s", "s"),
    ("importing bh_drake", "compile.import_s", "s"),
)


def _at(doc: dict, path: str):
    for part in path.split("."):
        if not isinstance(doc, dict) or part not in doc:
            return None
        doc = doc[part]
    return doc


BENCH_OUTPUTS = (PROFILE.name, AB_STEP.name, CALL_COST.name, CALL_TIMES.name, FRICTION.name)


def bench_docs(bench_dir: Path = BENCHES) -> list[dict]:
    """Every bench.json in ``bench_dir`` (not the benchmarks' outputs), newest first
    (two of one time, committed together, by their file names: DATE-WHAT.json)."""
    paths = sorted((p for p in Path(bench_dir).glob("*.json") if p.name not in BENCH_OUTPUTS),
                   key=lambda p: p.name)
    docs = [json.loads(p.read_text()) for p in paths]
    missing = [d for d in docs if "measured" not in d]
    if missing:
        raise ValueError(f"{bench_dir}: a bench.json without 'measured' (when and on which "
                         "commit it ran): write it with today's `bh-drake bench`")
    order = sorted(range(len(docs)), key=lambda i: (docs[i]["measured"]["utc"], i), reverse=True)
    return [docs[i] for i in order]


def bench_title(m: dict) -> str:
    sha = m.get("git_sha") or m.get("committed_in") or "unknown commit"
    return f"{m['utc'][:16].replace('T', ' ')} UTC, {sha[:7]}{'-dirty' * sha.endswith('-dirty')}"


def bench_provenance(m: dict) -> list[str]:
    """What the title's commit is, where the bench did not record its own."""
    lines = [f"The code: {m['code']}." if m.get("code") else ""]
    if m.get("backfilled"):
        lines.append(f"Backfilled: {m['backfilled']}.")
    return [" ".join(x for x in lines if x), ""] if any(lines) else []


def performance_md(bench_dir: Path = BENCHES) -> str:
    """docs/performance.md: a table per bench.json in ``bench_dir``, with the
    machine's speed (so benches from different days compare)."""
    out = ["# Performance", "",
           "Generated from `docs/bench/*.json` (each written by `bh-drake bench --out DIR`, "
           "copied there as DATE[-WHAT].json) by `python -m bh_drake.docs "
           "render`, newest first, each named by when it ran and on which commit. Speed is "
           "measured by `bh-drake bench` and `benchmarks/`, never asserted in tests; "
           "`benchmarks/profile_step.py` writes the per-phase profile. Each table gives the "
           "machine's speed (its first rows) with the figures measured on it: compare two tables "
           "through it. The rows marked *paired* advance the pipeline and its floor alternately "
           "in 20 ms pieces in one process (`bench.advance_paired`), so a change in the machine's "
           "speed falls on both; `benchmarks/ab_step.py` pairs two versions of the code the same "
           "way.", ""]
    for doc in bench_docs(bench_dir):
        m = doc.get("machine", {})
        out += [f"## {bench_title(doc['measured'])}", "", *bench_provenance(doc["measured"]),
                f"{m.get('cpus', '?')} cores, Python {m.get('python', '?')}, "
                f"{m.get('platform', '?')}", "", "| measure | value | unit | `bench.json` key |",
                "|---|---|---|---|"]
        out += [f"| {label} | {v(_at(doc, key))} | {unit} | `{key}` |"
                for label, key, unit in BENCH_ROWS if _at(doc, key) is not None]
        out.append("")
    for name, md in ((AB_STEP.name, ab_md), (CALL_COST.name, call_cost_md),
                     (CALL_TIMES.name, call_times_md), (FRICTION.name, friction_md)):
        if (Path(bench_dir) / name).exists():
            out += md(json.loads((Path(bench_dir) / name).read_text()))
    profile = Path(bench_dir) / PROFILE.name
    if profile.exists():
        out += profile_md(json.loads(profile.read_text()))
    return "\n".join(out)


def ab_md(doc: dict) -> list[str]:
    """What the tree saves a step against a ref, paired in one process
    (benchmarks/ab_step.py), per phase."""
    windows = [k for k, w in doc.items() if isinstance(w, dict)]
    out = ["## What the last change saved, paired", "",
           f"`python benchmarks/ab_step.py {doc['ref']} OUT`: the default pipeline of "
           f"`{doc['ref']}` and of this tree in one process, advanced alternately in 20 ms "
           "pieces, so a change in the machine's speed falls on both; CPU time a step, the "
           f"least of {doc['repeats']} runs of each.", "",
           f"| phase | `{doc['ref']}` (us a step) | this tree (us a step) | saved (us a step) |",
           "|---|---|---|---|"]
    out += [f"| {w} | {v(doc[w]['ref_us_per_step'])} | {v(doc[w]['tree_us_per_step'])} | "
            f"{v(doc[w]['saved_us_per_step'])} |" for w in windows]
    return out + [""]


def call_cost_md(doc: dict) -> list[str]:
    """What one call from Drake into Python costs in the pipeline's step
    (benchmarks/callback_cost.py)."""
    return ["## What a call into Python costs", "",
            f"`python benchmarks/callback_cost.py OUT`: the pipeline with {doc['k']} more "
            "Python systems that only copy a 3-vector (one output calc, one Eval, one "
            "SetFromVector a step each), against the pipeline without them, paired in one "
            f"process over the {doc['window']} phase: {v(doc['python_call_us'])} us a call "
            f"(the least of {doc['repeats']}; all: "
            + ", ".join(v(x) for x in doc["python_call_us_all"]) + "). The same number of "
            "loggers of a C++ port, with no Python system: "
            + ", ".join(v(x) for x in doc["logger_us_all"])
            + f" us each a step (median {v(statistics.median(doc['logger_us_all']))}: near "
            "this pairing's noise). Times the calls a step of the profile below, the first is "
            "what the framework's dispatch costs before any body runs.", ""]


def call_times_md(doc: dict) -> list[str]:
    """Each call from Drake into Python, timed in the step (benchmarks/callback_times.py)."""
    out = ["## What each call into Python takes, in the step", "",
           "`python benchmarks/callback_times.py OUT`: every callback the default pipeline's "
           "Python systems give Drake (each output's calc, each update, and the simulator's "
           "monitor) timed as it runs in the step, less the callbacks its Evals cause; the "
           f"least of {doc['repeats']} runs. The rest of a step is Drake's C++: the plant, the "
           "C++ systems and the dispatch into Python.", ""]
    for phase, w in doc.items():
        if not isinstance(w, dict):
            continue
        out += [f"### {phase} (t = {v(w['t'][0])} to {v(w['t'][1])} s)", "",
                f"{v(w['us_per_step'])} us a step, {v(w['python_us_per_step'])} of it in "
                f"{v(w['calls_per_step'])} calls into Python a step.", "",
                "| callback (system.port or .update) | us per step | calls per step |",
                "|---|---|---|"]
        out += [f"| `{k}` | {v(r['us_per_step'])} | {v(r['calls_per_step'])} |"
                for k, r in w["callbacks"].items() if r["calls_per_step"] >= 0.01]
        out.append("")
    return out


def _band(b: dict) -> str:
    lo, hi = b["slip_mm_s"]
    return f"{v(lo)} to {v(hi)}" if hi is not None else f"{v(lo)} and more"


def friction_md(doc: dict) -> list[str]:
    """How much of its friction cone a sliding fingertip uses on each contact
    model (benchmarks/friction_regimes.py), and why the success criteria do
    not read it."""
    d, f = doc["presets"]["default"], doc["presets"]["fast"]
    ran = [s for s in d["samples"] if "error" not in s]
    at_cone = {p: sum(1 for s in doc["presets"][p]["samples"]
                      if "error" not in s and s["max_use"] >= 0.999) for p in ("default", "fast")}
    slips = [s["max_slip_mm_s"] for s in ran]
    out = ["## Friction while a fingertip slides: why the fast preset's verdicts differ", "",
           f"`python benchmarks/friction_regimes.py OUT {doc['samples_drawn']} {doc['shape']}`: "
           f"AFIM's grasp of the {doc['shape']}es among the first {doc['samples_drawn']} draws "
           f"of `{doc['spec']}` ({len(ran)} grasped, {len(d['samples']) - len(ran)} refused by "
           f"the planner), sampled every {v(doc['every_s'] * 1e3)} ms over the first "
           f"{v(doc['window_s'])} s of force control; per finger in contact (F_n > "
           f"{v(doc['in_contact_n'])} N), its friction use |f_t| / (mu F_n), as the metrics take "
           "it from the contact sensor, against its slip speed (the distal link's tangential "
           "velocity against the object at the sensor's contact point).", "",
           "| slip speed (mm/s) | default: rows | median use | 90th percentile | "
           "fast: rows | median use | 90th percentile |", "|---|---|---|---|---|---|---|"]
    out += [f"| {_band(a)} | {a['rows']} | {v(a['median_use'])} | {v(a['p90_use'])} | "
            f"{b['rows']} | {v(b['median_use'])} | {v(b['p90_use'])} |"
            for a, b in zip(d["bands"], f["bands"])]
    return out + [
        "", f"Every one of these grasps slides while its force rises (the default's fastest "
        f"slip {v(min(slips))} to {v(max(slips))} mm/s a grasp). Sliding at 1 to 3 mm/s, a point "
        f"contact (the fast preset) sits on its friction cone (median use "
        f"{v(f['bands'][2]['median_use'])}); a hydroelastic patch (the default) sliding as fast "
        f"uses {v(d['bands'][2]['median_use'])} of it: its friction grows with the slip speed "
        "over millimetres a second (the discrete solver's regularization, which this does not "
        "tell apart from the patch's own). A grasp reached the cone (use >= 0.999) in "
        f"{at_cone['fast']} of {len(ran)} on the fast preset and {at_cone['default']} of "
        f"{len(ran)} on the default. So the friction cone's margin (mu F_n - |f_t| over the "
        "hold: `min_friction_margin_n`, `left_friction_cone`) reads the contact model's "
        "friction as much as the grasp, and it is kept as a diagnostic only. The success "
        "criteria read the slip itself, from the contacts' geometry: how far each contact "
        "moved over the object's surface (`contact_slip_mm`) and how far the object turned "
        "in the hand (`object_rotation_deg`), the same on both contact models "
        "(sweeps/grasp_robustness.yaml gives the bounds and their reasons).", ""]


def profile_md(doc: dict, top: int = 8) -> list[str]:
    """The per-phase profile (benchmarks/profile_step.py): each window's time per
    step against its torque-replay floor, and its top entries by own time."""
    out = ["## Where a step goes, by phase", "",
           "`python benchmarks/profile_step.py OUT` (cProfile over each window of the default "
           "pipeline; the Python's share is the closed loop less the same plant replaying the "
           "logged torques). Own time per step; `AdvanceTo` is the C++ plant and the dispatch "
           "into Python.", ""]
    for phase, w in doc.items():
        out += [f"### {phase} (t = {v(w['t'][0])} to {v(w['t'][1])} s)", "",
                f"{v(w['us_per_step'])} us a step against a floor of "
                f"{v(w['floor_us_per_step'])} us: Python {v(w['python_us_per_step'])} us a step"
                + (f", in {v(w['callbacks_per_step'])} calls from Drake into Python (a count, "
                   "not a time)." if "callbacks_per_step" in w else "."),
                "", "| function | us per step | share of a profiled step | calls per step |",
                "|---|---|---|---|"]
        out += [f"| `{e['function']}` | {v(e['us_per_step'])} | {v(e['share'])} | "
                f"{v(e['calls_per_step'])} |" for e in w["top"][:top]]
        out.append("")
    return out


HANDS_MD = Path("docs/hands.md")
HAND_CLAIMS = Path("docs/hands")       # MODEL_claims.json, each a benchmarks/ script's output


def _hands_blocks() -> dict:
    """{MODEL_claims: the hand's table} of each hand of the table with a
    claims file (docs/hands/MODEL_claims.json) and a block of it."""
    out = {}
    for model, made in unchecked_hands():
        path = HAND_CLAIMS / f"{model}_claims.json"
        if path.exists():
            block = made.claims_block(json.loads(path.read_text()))
            if block is not None:
                out[f"{model}_claims"] = block
    return out


def rendered(results: dict) -> dict:
    """{path: the text it must have}: README.md, docs/config.md,
    docs/performance.md, docs/tuning.md, and docs/hardware.md's,
    docs/sweeps.md's and docs/hands.md's generated blocks."""
    tuning = load_tuning()
    return {README: apply_blocks(README.read_text(), blocks(results, tuning, load_sweeps())),
            CONFIG_MD: config_doc.markdown(), PERFORMANCE_MD: performance_md(),
            TUNING_MD: tuning_md(tuning),
            HARDWARE_MD: apply_blocks(HARDWARE_MD.read_text(), hardware_blocks()),
            SWEEPS_MD: apply_blocks(SWEEPS_MD.read_text(), sweep_blocks()),
            HANDS_MD: apply_blocks(HANDS_MD.read_text(), _hands_blocks())}


def results_text(results: dict) -> str:
    return json.dumps(results, indent=1, sort_keys=True) + "\n"


def _collect(run_dir: Path, check: bool) -> int:
    if not check:
        RESULTS.write_text(results_text(collect(run_dir)))
        print(f"wrote {RESULTS} and the figures")
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        fresh = json.loads(results_text(collect(run_dir, Path(tmp))))
    stored = json.loads(RESULTS.read_text())
    differ = differences(stored, fresh)
    if differ:
        print(f"{RESULTS} differs from the run in {run_dir} at {len(differ)} value(s), "
              f"beyond {CHECK_RTOL:g} relative (run: make docs): " + "; ".join(differ[:5]),
              file=sys.stderr)
        return 1
    print(f"{RESULTS} equals the run in {run_dir} (every number within {CHECK_RTOL:g} "
          "relative, everything else equal)")
    return 0


def differences(stored, fresh, path: str = "") -> list[str]:
    """Where two results documents differ: 'path: stored -> fresh' for a key
    or length one lacks, a value that is not a number and differs, or a number
    beyond CHECK_RTOL relative of the other (NaN equals NaN)."""
    if isinstance(stored, dict) and isinstance(fresh, dict):
        out = [f"{path}/{k}: {'missing' if k not in stored else stored[k]!r} -> "
               f"{'missing' if k not in fresh else fresh[k]!r}"
               for k in sorted(set(stored) ^ set(fresh))]
        for k in sorted(set(stored) & set(fresh)):
            out += differences(stored[k], fresh[k], f"{path}/{k}")
        return out
    if isinstance(stored, list) and isinstance(fresh, list) and len(stored) == len(fresh):
        return [d for i, (a, b) in enumerate(zip(stored, fresh))
                for d in differences(a, b, f"{path}[{i}]")]
    if _is_number(stored) and _is_number(fresh):
        a, b = float(stored), float(fresh)
        if (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=CHECK_RTOL,
                                                               abs_tol=CHECK_ATOL):
            return []
    elif stored == fresh:
        return []
    return [f"{path}: {stored!r} -> {fresh!r}"]


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m bh_drake.docs", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    c = sub.add_parser("collect", help="docs/results.json and figures from a run folder")
    c.add_argument("run_dir", type=Path)
    c.add_argument("--check", action="store_true",
                   help="write nothing; exit 1 if the run's numbers differ from the file's")
    r = sub.add_parser("render", help="README blocks, docs/config.md and docs/performance.md from the files")
    r.add_argument("--check", action="store_true", help="write nothing; exit 1 on a difference")
    t = sub.add_parser("tuning", help="docs/tuning.json and figures from tuning study folders")
    t.add_argument("dirs", type=Path, nargs="+", metavar="DIR")
    lt = sub.add_parser("loop-tune", help="docs/hardware/loop_tune.json from the tune folders "
                        "of sweeps/tune/loop_*.yaml")
    lt.add_argument("dirs", type=Path, nargs="+", metavar="DIR")
    sw = sub.add_parser("sweep", help="docs/sweeps/NAME.json from a finished sweep's folder")
    sw.add_argument("dir", type=Path)
    sw.add_argument("name", help="the spec's name, sweeps/NAME.yaml")
    sw.add_argument("--first", type=int, metavar="K",
                    help="only DIR's first K samples (a longer sweep stopped part way)")
    args = p.parse_args(argv)
    if args.command == "sweep":
        try:
            print(f"wrote {write_sweep(args.dir, args.name, first=args.first)}")
        except ValueError as e:
            p.error(str(e))
        return 0
    if args.command == "collect":
        return _collect(args.run_dir, args.check)
    if args.command == "tuning":
        print(f"wrote {write_tuning(args.dirs)} and the figures")
        return 0
    if args.command == "loop-tune":
        print(f"wrote {write_loop_tune(args.dirs)}")
        return 0
    want = rendered(json.loads(RESULTS.read_text()))
    stale = [str(path) for path, text in want.items()
             if not path.exists() or path.read_text() != text]
    if args.check:
        if stale:
            print(f"out of date: {', '.join(stale)} (run: make docs)", file=sys.stderr)
        return 1 if stale else 0
    for path, text in want.items():
        path.write_text(text)
    print(f"wrote {', '.join(map(str, want))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""A study's report, rebuilt from its folder alone (``bh-drake tune-report DIR``):
DIR/trials.parquet, DIR/best.yaml, DIR/summary.json and DIR/figures/.

Scores are recomputed from the per-sample rows (the journal gives the gains
and the trials' states), so the report and the driver cannot disagree.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from ..config import Config
from ..load import load_config
from ..sweep.results import load_results
from ..sweep.sampling import config_value, format_value, n_samples
from ..sweep.spec import SpecError
from ..sweep.stats import wilson_interval
from .files import BEST, HELDOUT, SPEC_FILE, load_trials, load_tune_spec, read_rows
from .objective import is_better, trial_scores, trials_to_fraction
from .plots import plot_gains, plot_history, plot_pareto

TRIALS = "trials.parquet"
SUMMARY = "summary.json"


def trial_records(spec, trials, rows) -> list[dict]:
    """One plain dict per trial: number, state, gains, scores (from its rows), message."""
    records = []
    for t in trials:
        rec = {"trial": t.number, "state": t.state.name, **{k: t.params.get(k)
                                                             for k in spec.gain_keys}}
        have = rows.get(t.number, {})
        complete = t.state.name == "COMPLETE" and len(have) == len(_sample_ids(spec))
        scores = trial_scores(spec, [have[s] for s in sorted(have)]) if complete else None
        rec.update(_score_columns(spec, scores))
        rec["message"] = str(t.user_attrs.get("message", ""))
        records.append(rec)
    return records


def _sample_ids(spec) -> range:
    return range(n_samples(spec.sweep))


def _score_columns(spec, scores) -> dict:
    nan = math.nan
    cols = {"objective": nan, "n_samples": 0, "n_success": 0, "success_rate": nan,
            "success_low": nan, "success_high": nan, "n_error": 0, "feasible": False}
    for c in spec.constraints:
        cols[f"constraint:{c.name}"] = nan
    if scores is None:
        return cols
    cols.update({k: scores[k] for k in ("objective", "n_samples", "n_success",
                                        "success_rate", "success_low", "success_high",
                                        "n_error", "feasible")})
    for c, v in zip(spec.constraints, scores["constraints"]):
        # The statistic itself (the violation is it minus the bound).
        cols[f"constraint:{c.name}"] = v + c.value if c.bound == "max" else c.value - v
    cols.update(scores["summary"])
    return cols


def _margin(spec, r) -> float:
    """The trial's smallest relative margin to its constraints' bounds (inf without any)."""
    margins = [(c.value - r[f"constraint:{c.name}"] if c.bound == "max"
                else r[f"constraint:{c.name}"] - c.value) / max(abs(c.value), 1e-300)
               for c in spec.constraints]
    return min(margins, default=math.inf)


def _success_margin(spec, r) -> float:
    """The trial's smallest relative margin of its draws' 95th percentile to
    each upper bound of the success criterion (inf without one; -inf where the
    percentile is unknown)."""
    margins = []
    for metric, bound in spec.sweep.success.items():
        if "max" in bound:
            p95 = r.get(f"{metric}:p95", math.nan)
            margins.append(-math.inf if math.isnan(p95) else
                           (bound["max"] - p95) / max(abs(bound["max"]), 1e-300))
    return min(margins, default=math.inf)


def best_record(spec, records) -> dict | None:
    """The feasible complete trial with the best objective. A success rate ties
    often (every draw a success); a tie goes to the trial with the most margin
    to its constraints (the least chattering under a torque-TV bound), then the
    most margin of its draws to the success criterion's bounds (their 95th
    percentile: of the trials that pass every draw, the one that passes them
    by most), then to the lowest trial number."""
    goal = spec.objective.goal if spec.objective.kind == "metric" else "maximize"
    best = None
    for r in records:
        if r["state"] != "COMPLETE" or not r["feasible"] or math.isnan(r["objective"]):
            continue
        if best is None or is_better(r["objective"], best["objective"], goal) or \
                (r["objective"] == best["objective"] and _tie_key(spec, r) > _tie_key(spec, best)):
            best = r
    return best


def _tie_key(spec, r) -> tuple:
    return _margin(spec, r), _success_margin(spec, r)


def best_preset(spec, record) -> str:
    """best.yaml's text: the spec's preset with the best trial's gains, as a
    preset (only what differs from the defaults)."""
    from pydrake.common.yaml import yaml_dump_typed      # Drake's typed YAML
    gains = {k: record[k] for k in spec.gain_keys}
    cfg = load_config(spec.sweep.config, [f"{k}={format_value(v)}" for k, v in gains.items()])
    cfg.preset = f"tuned {spec.controller}"
    head = (f"# bh-drake tune: {spec.controller}'s best feasible gains (trial "
            f"{record['trial']}, {spec.objective.label} {record['objective']:.6g}), on the "
            f"preset {spec.sweep.config or 'default'}.\n")
    return head + yaml_dump_typed(cfg, defaults=Config())


def is_default(summary: dict) -> bool:
    """Whether the best trial's gains are the preset's own (trial 0's)."""
    best = summary.get("best")
    return best is not None and best["gains"] == summary["default_gains"]


def _heldout(out: Path, spec, same: bool) -> dict | None:
    """The held-out sweeps' success counts and intervals; with ``same`` (the
    best gains are the preset's) the default's rows are the tuned ones too."""
    if spec.heldout is None:
        return None
    doc = {"seed": spec.heldout.seed, "samples": spec.heldout.samples}
    for name in ("default", "tuned"):
        if name == "tuned" and same:
            doc[name] = None if doc["default"] is None else {**doc["default"],
                                                             "same_as_default": True}
            continue
        where = out / HELDOUT / name
        stale = name == "tuned" and (not (out / BEST).is_file() or not (where / BEST).is_file()
                                     or (where / BEST).read_text() != (out / BEST).read_text())
        if not (where / SPEC_FILE).is_file() or stale:    # none, or of another best
            doc[name] = None
            continue
        df = load_results(where)
        k, n = int(df["success"].sum()), len(df)
        lo, hi = wilson_interval(k, n)
        doc[name] = {"n": n, "successes": k, "rate": k / n if n else None,
                     "interval": [lo, hi]}
    return doc


def default_gains(spec) -> dict:
    """The gains of the spec's preset (the defaults the tuned ones are compared with)."""
    cfg = load_config(spec.sweep.config)
    return {k: config_value(cfg, k) for k in spec.gain_keys}


def _summary(spec, records, best) -> dict:
    goal = spec.objective.goal if spec.objective.kind == "metric" else "maximize"
    values = [r["objective"] if r["state"] == "COMPLETE" and r["feasible"] else None
              for r in records]
    states = [r["state"] for r in records]
    doc = {"controller": spec.controller, "experiment": spec.sweep.experiment,
           "config": spec.sweep.config or "",
           "objective": spec.objective.label, "goal": goal,
           "budget": {"trials": spec.trials, "samples": len(_sample_ids(spec))},
           "trials": {s.lower(): states.count(s) for s in ("COMPLETE", "FAIL", "RUNNING")},
           "default_gains": default_gains(spec),
           "search": {g.key: g.to_yaml() for g in spec.gains},
           "best": None, "trials_to_95": trials_to_fraction(values, goal)}
    if best is not None:
        doc["best"] = {"trial": best["trial"], "gains": {k: best[k] for k in spec.gain_keys},
                       "objective": best["objective"], "success_rate": best["success_rate"],
                       "interval": [best["success_low"], best["success_high"]],
                       "constraints": {c.name: best[f"constraint:{c.name}"]
                                       for c in spec.constraints}}
    return doc


def build_tune_report(out) -> dict:
    """Writes trials.parquet, best.yaml, summary.json and the figures of the
    study in ``out``; returns the summary. SpecError without a study there."""
    out = Path(out)
    if not (out / SPEC_FILE).is_file():
        raise SpecError(f"{out}: no tune spec (allowed: a folder bh-drake tune wrote)")
    spec = load_tune_spec(out / SPEC_FILE)
    records = trial_records(spec, load_trials(out), read_rows(out))
    _write_trials(out / TRIALS, records)
    best = best_record(spec, records)
    if best is not None:
        (out / BEST).write_text(best_preset(spec, best))
    doc = _summary(spec, records, best)
    doc["heldout"] = _heldout(out, spec, is_default(doc))
    (out / SUMMARY).write_text(json.dumps(doc, indent=2, allow_nan=False, default=_json) + "\n")
    figures = out / "figures"
    figures.mkdir(exist_ok=True)
    plot_history(spec, records, figures / "history.png")
    plot_gains(spec, records, figures / "gains.png")
    if spec.constraints:
        plot_pareto(spec, records, figures / "pareto.png")
    return doc


def _json(v):
    if hasattr(v, "item"):
        return v.item()
    raise TypeError(type(v).__name__)


def _write_trials(path: Path, records: list[dict]) -> None:
    import pandas as pd                    # heavy: only when a report is written
    df = pd.DataFrame.from_records(records)
    tmp = path.with_name(f".{path.name}.tmp")
    df.to_parquet(tmp, index=False)
    tmp.replace(path)


def format_tune_summary(doc: dict) -> str:
    """A few lines for the terminal."""
    lines = [f"tune {doc['controller']} ({doc['experiment']}): "
             f"{doc['trials'].get('complete', 0)} trials complete, "
             f"{doc['trials'].get('fail', 0)} failed of {doc['budget']['trials']}, "
             f"{doc['budget']['samples']} samples each"]
    b = doc["best"]
    if b is None:
        lines.append("no feasible trial")
    else:
        gains = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                          for k, v in b["gains"].items())
        lo, hi = b["interval"]
        lines.append(f"best: trial {b['trial']}, {doc['objective']} {b['objective']:.4g} "
                     f"(success {b['success_rate']:.0%}, 95% [{lo:.2f}, {hi:.2f}]); {gains}")
    h = doc.get("heldout") or {}
    for name in ("default", "tuned"):
        if h.get(name):
            lo, hi = h[name]["interval"]
            lines.append(f"held-out {name} (seed {h['seed']}): {h[name]['successes']}/"
                         f"{h[name]['n']} succeed, 95% [{lo:.2f}, {hi:.2f}]")
    return "\n".join(lines)

"""A sweep's report, rebuilt from DIR/spec.yaml and the Parquet part files
alone (a partial sweep too): DIR/summary.json and the figures (``figures``).

summary.json, per controller: ``n`` rows, ``successes``, ``success_rate``
with its Wilson 95 % score interval, rows by status, and the median, 5th and
95th percentiles of each metric over the rows that have it (a true/false
metric counts as 1/0); and the rows by status over all controllers.
"""
from __future__ import annotations

import json
from pathlib import Path

from .figures import write_figures
from .results import STATUSES, load_results, metric_names
from .sampling import n_samples
from .spec import load_spec
from .stats import metric_stats, wilson_interval


def status_counts(df) -> dict:
    counts = df["status"].value_counts().to_dict() if len(df) else {}
    return {s: int(counts.get(s, 0)) for s in STATUSES}


def controller_summary(rows, metrics) -> dict:
    n = int(len(rows))
    k = int(rows["success"].fillna(False).astype(bool).sum()) if n else 0
    lo, hi = wilson_interval(k, n)
    return {"n": n, "successes": k, "success_rate": k / n if n else None,
            "success_ci95": [lo, hi], "status": status_counts(rows),
            "metrics": {m: metric_stats(rows[m]) if m in rows else metric_stats([])
                        for m in metrics}}


def summarize(spec, df) -> dict:
    metrics = metric_names(spec.experiment)
    expected = n_samples(spec) * len(spec.controllers)
    return {"experiment": spec.experiment, "rows": int(len(df)), "expected_rows": expected,
            "complete": int(len(df)) == expected, "status": status_counts(df),
            "success_criteria": spec.success,
            "controllers": {c: controller_summary(df[df["controller"] == c], metrics)
                            for c in spec.controllers}}


def build_report(out) -> dict:
    """Writes DIR/summary.json and DIR/figures/*.png from DIR's files; the summary."""
    out = Path(out)
    spec = load_spec(out / "spec.yaml")
    df = load_results(out)
    doc = summarize(spec, df)
    (out / "summary.json").write_text(json.dumps(doc, indent=2) + "\n")
    write_figures(spec, df, out / "figures")
    return doc


def format_summary(doc: dict) -> str:
    """A short table: per controller, rows, successes and the rate with its interval."""
    lines = [f"{doc['experiment']}: {doc['rows']}/{doc['expected_rows']} rows "
             f"({', '.join(f'{k} {v}' for k, v in doc['status'].items())})",
             f"{'controller':<28} {'n':>5} {'successes':>9} {'rate':>8}  95% interval"]
    for name, c in doc["controllers"].items():
        rate = "-" if c["success_rate"] is None else f"{c['success_rate']:.3f}"
        lo, hi = c["success_ci95"]
        lines.append(f"{name:<28} {c['n']:>5} {c['successes']:>9} {rate:>8}  "
                     f"[{lo:.3f}, {hi:.3f}]")
    return "\n".join(lines)

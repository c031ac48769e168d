"""Two sweeps of the same draws side by side: do they agree?

``compare_sweeps(A, B)`` pairs the rows of two sweep folders by (sample_id,
controller) -- the same spec and seed give the same draws, whatever the
preset under them (``bh-drake sweep --fast`` beside a default run, say) --
and reports per controller: the pairs, the share whose success agrees, the
rank (Spearman) correlation of every metric over the pairs where both have a
value, and the disagreeing cases with their parameters. Written by
``bh-drake sweep-compare A B`` to A/compare_<B's name>.json.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .results import load_results, metric_names
from .run import SPEC_FILE
from .spec import SpecError, load_spec
from .stats import wilson_interval


def rank_correlation(a, b) -> float:
    """Spearman's rho: Pearson's r of the average ranks (NaN below 3 pairs or
    when either side is constant)."""
    # pandas is a heavy import, paid only when sweeps are compared.
    import pandas as pd
    a, b = pd.Series(a, dtype=float), pd.Series(b, dtype=float)
    keep = a.notna().to_numpy() & b.notna().to_numpy()
    if keep.sum() < 3:
        return float("nan")
    ra, rb = a[keep].rank().to_numpy(), b[keep].rank().to_numpy()
    if ra.std() == 0 or rb.std() == 0:
        return float("nan")
    return float(np.corrcoef(ra, rb)[0, 1])


def _paired(dir_a, dir_b):
    specs = [load_spec(Path(d) / SPEC_FILE) for d in (dir_a, dir_b)]
    a, b = specs
    if (a.experiment, a.seed, a.parameters) != (b.experiment, b.seed, b.parameters):
        raise SpecError(f"{dir_b}: not the same draws as {dir_a} (allowed: two sweeps of "
                        "one spec's experiment, seed and parameters)")
    rows = load_results(dir_a).merge(load_results(dir_b), on=["sample_id", "controller"],
                                     suffixes=("_a", "_b"))
    return a, rows


def _controller_agreement(rows, metrics, keys) -> dict:
    agree = rows["success_a"] == rows["success_b"]
    n, k = len(rows), int(agree.sum())
    lo, hi = wilson_interval(k, n)
    bad = rows[~agree]
    cases = [{"sample_id": int(r["sample_id"]), "success_a": bool(r["success_a"]),
              "success_b": bool(r["success_b"]), "status": [r["status_a"], r["status_b"]],
              "params": {key: _plain(r[f"{key}_a"]) for key in keys},
              "metrics": {m: [_plain(r[f"{m}_a"]), _plain(r[f"{m}_b"])] for m in metrics}}
             for _, r in bad.iterrows()]
    return {"pairs": n, "agree": k, "success_agreement": k / n if n else float("nan"),
            "agreement_ci95": [lo, hi],
            "success_rate": [float(rows["success_a"].mean()), float(rows["success_b"].mean())],
            "rank_correlation": {m: rank_correlation(rows[f"{m}_a"], rows[f"{m}_b"])
                                 for m in metrics},
            "disagreeing": cases}


def _plain(v):
    return v.item() if hasattr(v, "item") else v


def compare_sweeps(dir_a, dir_b) -> dict:
    """The agreement of sweep ``dir_b`` with sweep ``dir_a`` (see the module)."""
    spec, rows = _paired(dir_a, dir_b)
    metrics = metric_names(spec.experiment)
    keys = spec.parameter_keys
    doc = {"a": str(dir_a), "b": str(dir_b), "experiment": spec.experiment,
           "configs": [load_spec(Path(d) / SPEC_FILE).config or "default"
                       for d in (dir_a, dir_b)],
           "controllers": {c: _controller_agreement(r, metrics, keys)
                           for c, r in rows.groupby("controller", sort=False)}}
    both = rows["success_a"] == rows["success_b"]
    doc["success_agreement"] = float(both.mean()) if len(rows) else float("nan")
    doc["pairs"] = len(rows)
    return doc


def write_comparison(dir_a, dir_b) -> tuple[dict, Path]:
    doc = compare_sweeps(dir_a, dir_b)
    path = Path(dir_a) / f"compare_{Path(dir_b).name}.json"
    path.write_text(json.dumps(doc, indent=2, default=float) + "\n")
    return doc, path


def format_comparison(doc: dict) -> str:
    a, b = doc["configs"]
    lines = [f"{doc['experiment']}: {doc['pairs']} paired runs, {a} (A) vs {b} (B); "
             f"success agreement {100 * doc['success_agreement']:.1f}%",
             f"{'controller':<14}{'pairs':>6}{'agree %':>9}{'A ok %':>8}{'B ok %':>8}  "
             "rank correlation of each metric"]
    for c, r in doc["controllers"].items():
        rho = ", ".join(f"{m} {v:.2f}" for m, v in r["rank_correlation"].items()
                        if v == v)
        lines.append(f"{c:<14}{r['pairs']:>6}{100 * r['success_agreement']:>9.1f}"
                     f"{100 * r['success_rate'][0]:>8.1f}{100 * r['success_rate'][1]:>8.1f}"
                     f"  {rho}")
        for case in r["disagreeing"]:
            lines.append(f"    sample {case['sample_id']}: A {case['success_a']}, "
                         f"B {case['success_b']}; {case['params']}")
    return "\n".join(lines)

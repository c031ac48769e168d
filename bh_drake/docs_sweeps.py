"""The sweep results a user reads in docs/sweeps.md, generated from
docs/sweeps/NAME.json (collected from a sweep's folder):

    python -m bh_drake.docs sweep DIR NAME [--first K]   # DIR: a `bh-drake sweep --out` folder

``--first K`` keeps DIR's first K samples (per grid cell): each draw is seeded
by its sample id, so they are the rows ``--samples K`` writes, and a longer sweep
stopped part way gives a complete K-sample entry.

An entry keeps the sweep's summary (per controller: samples, successes, the
Wilson interval, error rows), its success criteria, and where the rows came
from (the commits and Drake versions that wrote them, the samples and seed),
so the table says which code and which criterion it measured.
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import yaml

from . import registry, report
from .experiments.table import EXPERIMENTS
from .sweep.report import summarize
from .sweep.results import load_results, read_table
from .sweep.sampling import n_samples
from .sweep.spec import load_spec, success_of
from .sweep.stats import wilson_interval

SWEEPS = Path("docs/sweeps")
SWEEPS_MD = Path("docs/sweeps.md")
# What each criterion says, in the table's words.
_CRITERIA = {"max": "at most", "min": "at least", "equals": "equal to"}


def first_samples(out: Path, first: int):
    """DIR's rows of its first ``first`` samples and their summary, as the sweep
    ``--samples first`` would write them; ValueError unless all its rows are there."""
    spec = load_spec(out / "spec.yaml")
    if not 0 < first <= spec.samples:
        raise ValueError(f"--first: {first} (allowed: 1 to the sweep's samples, {spec.samples})")
    spec = dataclasses.replace(spec, samples=first)
    n = n_samples(spec)
    df = load_results(out)
    summary = summarize(spec, df[df["sample_id"] < n])
    if not summary["complete"]:
        raise ValueError(f"--first: {first} (DIR has {summary['rows']} of the "
                         f"{summary['expected_rows']} rows of its first {first} samples)")
    rows = read_table(out)
    return rows.filter(np.asarray(rows["sample_id"]) < n), summary


def collect_sweep(out: Path, first: int | None = None, now: dict | None = None) -> dict:
    """The docs entry of the sweep in folder ``out`` (its summary.json, spec.yaml
    and rows), or of its first ``first`` samples; with ``now`` (the spec's success
    criterion today) unlike the run's, the same rows judged by it too."""
    out = Path(out)
    spec = yaml.safe_load((out / "spec.yaml").read_text())
    if first is None:
        summary, rows = json.loads((out / "summary.json").read_text()), read_table(out)
    else:
        rows, summary = first_samples(out, first)
    return {"experiment": summary["experiment"], "method": spec["controllers"][0],
            "samples": first or spec["samples"], "of_samples": spec["samples"],
            "seed": spec["seed"], "rows": summary["rows"], "complete": summary["complete"],
            "success_criteria": summary["success_criteria"],
            "git_sha": sorted(set(map(str, rows.column("git_sha").to_pylist()))),
            "drake_version": sorted(set(map(str, rows.column("drake_version").to_pylist()))),
            "run_s": float(sum(w for w in rows.column("wall_s").to_pylist() if w is not None)),
            "controllers": {name: {k: c[k] for k in ("n", "successes", "success_rate",
                                                     "success_ci95", "status")}
                            for name, c in summary["controllers"].items()},
            "by_quartile": by_quartile(rows.to_pylist(), spec["controllers"][0],
                                       numeric_parameters(spec)),
            "near_bound": {name: near_bound(rows.to_pylist(), name,
                                            summary["success_criteria"])
                           for name in summary["controllers"]},
            "criterion_change": criterion_change(rows.to_pylist(),
                                                 summary["success_criteria"]),
            "judged_now": None if now is None or now == summary["success_criteria"] else
            {"criteria": now, "controllers": judged(rows.to_pylist(), now)}}


NEAR = 0.1          # a verdict is near its bound within this share of it
# The criterion before the slip was read from the motion (docs/design.md item 28):
# the friction cone's margin (then named `slipped`) in the place of the slip bounds.
SLIP_BOUNDS = ("contact_slip_mm", "object_rotation_deg", "object_translation_mm")
CONE = {"left_friction_cone": {"equals": False}}


def previous_criterion(criteria: dict) -> dict | None:
    """``criteria`` with its slip bounds replaced by the cone's (None without any)."""
    if not any(k in criteria for k in SLIP_BOUNDS):
        return None
    return {**{k: v for k, v in criteria.items() if k not in SLIP_BOUNDS}, **CONE}


def _verdict(row: dict, criteria: dict) -> bool:
    return row["status"] == "ok" and success_of(SimpleNamespace(success=criteria), row)


def criterion_change(rows: list, criteria: dict) -> dict | None:
    """Per controller, its verdicts under the previous criterion (the cone's)
    and under ``criteria`` on the same rows: successes and Wilson intervals of
    each, and the verdicts that changed, by the bounds that turned them."""
    old = previous_criterion(criteria)
    if old is None:
        return None
    then, now, out = judged(rows, old), judged(rows, criteria), {}
    for name in then:
        mine = [r for r in rows if r["controller"] == name]
        flips = [(_verdict(r, old), _verdict(r, criteria), r) for r in mine]
        failed_by = {}
        for r in (r for b, a, r in flips if b and not a):
            for key in SLIP_BOUNDS:
                if key in criteria and not _verdict(r, {key: criteria[key]}):
                    failed_by[key] = failed_by.get(key, 0) + 1
        out[name] = {"n": now[name]["n"], "previous": then[name]["successes"],
                     "now": now[name]["successes"],
                     "previous_ci95": then[name]["success_ci95"],
                     "now_ci95": now[name]["success_ci95"],
                     "to_fail": sum(b and not a for b, a, _ in flips),
                     "to_pass": sum(a and not b for b, a, _ in flips),
                     "failed_by": failed_by}
    return {"previous_criteria": old, "controllers": out}


def judged(rows: list, criteria: dict) -> dict:
    """Per controller, the rows' verdicts by ``criteria`` (a spec's success
    bounds, judged from the rows' metrics; an error row fails): n, successes,
    the rate and its Wilson interval."""
    out = {}
    for name in sorted({r["controller"] for r in rows}):
        verdicts = [_verdict(r, criteria) for r in rows if r["controller"] == name]
        k, n = sum(verdicts), len(verdicts)
        out[name] = {"n": n, "successes": k, "success_rate": k / n if n else float("nan"),
                     "success_ci95": list(wilson_interval(k, n))}
    return out


def near_bound(rows: list, controller: str, criteria: dict) -> int:
    """How many of ``controller``'s simulated runs have a metric with a max or
    min bound within NEAR of it (|value - bound| <= NEAR |bound|): the verdicts a
    small change of the run could turn."""
    bounds = [(key, value) for key, rule in criteria.items() for op, value in rule.items()
              if op in ("max", "min")]
    return sum(1 for r in rows if r["controller"] == controller and r["status"] == "ok"
               and any(r.get(key) is not None and abs(r[key] - b) <= NEAR * abs(b)
                       for key, b in bounds))


def numeric_parameters(spec: dict) -> list[str]:
    """The spec's sampled parameters with a numeric range (not a choice)."""
    return [k for k, rule in spec["parameters"].items()
            if any(kind in rule for kind in ("uniform", "loguniform", "normal"))]


def by_quartile(rows: list, controller: str, parameters) -> dict:
    """Per parameter, ``controller``'s success among its simulated runs (status
    ok) in each quartile of the parameter's drawn values: {parameter:
    {"edges": 5 values, "runs": [4], "success_rate": [4]}}."""
    ran = [r for r in rows if r["controller"] == controller and r["status"] == "ok"]
    out = {}
    for key in parameters:
        values = sorted(r[key] for r in ran)
        if len(values) < 4:
            continue
        edges = [values[0]] + [values[(len(values) * q) // 4] for q in (1, 2, 3)] + [values[-1]]
        runs, rates = [], []
        for q in range(4):
            inside = [r for r in ran if edges[q] <= r[key] and
                      (r[key] < edges[q + 1] or (q == 3 and r[key] <= edges[4]))]
            runs.append(len(inside))
            rates.append(sum(bool(r["success"]) for r in inside) / len(inside)
                         if inside else None)
        out[key] = {"edges": edges, "runs": runs, "success_rate": rates}
    return out


def write_sweep(out: Path, name: str, docs: Path = SWEEPS, first: int | None = None,
                specs: Path = Path("sweeps")) -> Path:
    spec = Path(specs) / f"{name}.yaml"
    now = yaml.safe_load(spec.read_text())["success"] if spec.exists() else None
    entry = collect_sweep(out, first, now)  # before any write: a refused --first writes nothing
    docs.mkdir(parents=True, exist_ok=True)
    path = docs / f"{name}.json"
    path.write_text(json.dumps(entry, indent=1, sort_keys=True) + "\n")
    return path


def _pct(x: float) -> str:
    return f"{100 * x:.1f}%"


def _value(x) -> str:
    return str(x).lower() if isinstance(x, bool) else report.format_value(x)


def criteria_text(criteria: dict) -> str:
    return "; ".join(f"`{key}` {_CRITERIA[op]} {_value(value)}"
                     for key, rule in criteria.items() for op, value in rule.items())


def quartile_block(doc: dict) -> list[str]:
    """Where the method fails: its success in each quartile of each parameter."""
    method = doc["method"]
    lines = ["", f"`{method}`'s success among its simulated runs, by quartile of each "
             "sampled parameter (the quartile's range in brackets, in the key's unit: "
             "[config.md](config.md)):", "",
             "| parameter | 1st quartile | 2nd | 3rd | 4th |", "|---|---|---|---|---|"]
    for key, q in doc["by_quartile"].items():
        e = q["edges"]
        cells = [f"{_pct(r) if r is not None else 'none'} of {n} [{_value(e[i])}, "
                 f"{_value(e[i + 1])}]" for i, (r, n) in enumerate(zip(q["success_rate"],
                                                                    q["runs"]))]
        lines.append(f"| `{key}` | " + " | ".join(cells) + " |")
    return lines


def _first_text(doc: dict) -> str:
    """Where a ``--first`` entry's rows come from ('' for a whole sweep's)."""
    of, k = doc.get("of_samples", doc["samples"]), doc["samples"]
    return "" if of == k else (f"; the first {k} samples of a `--samples {of}` sweep, the "
                               "same rows, as each draw is seeded by its sample id")


def sweep_block(doc: dict, spec_path: str) -> str:
    """The table of one sweep entry: per controller its success rate and interval."""
    lines = [f"`bh-drake sweep {spec_path} --out DIR --samples {doc['samples']}` (seed "
             f"{doc['seed']}; {doc['rows']} rows"
             + ("" if doc["complete"] else ", not complete") + ", written by commit "
             f"{', '.join(sha[:7] for sha in doc['git_sha'])} on Drake "
             f"{', '.join(doc['drake_version'])}{_first_text(doc)}). "
             f"Success: {criteria_text(doc['success_criteria'])}. A sample the planner "
             "refuses is an error row, and not a success.", "",
             f"A verdict is *near its bound* when a bounded metric lies within "
             f"{NEAR:.0%} of its bound.", "",
             "| controller | samples | success | 95% interval | refused (error rows) | "
             "near a bound |", "|---|---|---|---|---|---|"]
    for name, c in doc["controllers"].items():
        lo, hi = c["success_ci95"]
        space = EXPERIMENTS[doc["experiment"]].space
        lines.append(f"| `{name}` ({registry.label(space, name)}) | {c['n']} | "
                     f"{_pct(c['success_rate'])} ({c['successes']}) | "
                     f"[{_pct(lo)}, {_pct(hi)}] | {c['status'].get('error', 0)} | "
                     f"{doc['near_bound'][name]} |")
    return "\n".join(lines + now_block(doc) + change_block(doc) + quartile_block(doc))


def now_block(doc: dict) -> list[str]:
    """The same rows judged by the spec's criterion today, when it is not the run's."""
    now = doc.get("judged_now")
    if not now:
        return []
    lines = ["", f"The spec's criterion has changed since this run; the same rows judged by "
             f"today's ({criteria_text(now['criteria'])}):", "",
             "| controller | samples | success | 95% interval |", "|---|---|---|---|"]
    for name, c in now["controllers"].items():
        lo, hi = c["success_ci95"]
        lines.append(f"| `{name}` | {c['n']} | {_pct(c['success_rate'])} ({c['successes']}) | "
                     f"[{_pct(lo)}, {_pct(hi)}] |")
    return lines


def change_block(doc: dict) -> list[str]:
    """The same rows judged by the previous criterion (the friction cone's) and
    by this one (the slip read from the motion), and what changed."""
    change = doc.get("criterion_change")
    if not change:
        return []
    lines = ["", "The same rows judged by the criterion before (the cone's: "
             f"{criteria_text(change['previous_criteria'])}) and by this one:", "",
             "| controller | before: success | 95% interval | now: success | 95% interval | "
             "pass -> fail (the bound that turned it) | fail -> pass |",
             "|---|---|---|---|---|---|---|"]
    for name, c in change["controllers"].items():
        by = ", ".join(f"`{k}` {n}" for k, n in c["failed_by"].items()) or "none"
        lines.append(
            f"| `{name}` | {c['previous']} of {c['n']} | [{_pct(c['previous_ci95'][0])}, "
            f"{_pct(c['previous_ci95'][1])}] | {c['now']} of {c['n']} | "
            f"[{_pct(c['now_ci95'][0])}, {_pct(c['now_ci95'][1])}] | {c['to_fail']} ({by}) | "
            f"{c['to_pass']} |")
    return lines


def load_sweeps(docs: Path = SWEEPS, specs: Path = Path("sweeps")) -> dict:
    """{NAME: docs/sweeps/NAME.json} of the sweeps judged by their spec's
    current success criterion (sweeps/NAME.yaml): run on it, or their rows
    judged by it at collection (``judged_now``, whose rates replace the run's);
    one judged by another criterion only is docs/sweeps.md's record, not a
    rate to quote beside a claim."""
    out = {}
    for path in sorted(Path(docs).glob("*.json")):
        doc = json.loads(path.read_text())
        spec = Path(specs) / f"{path.stem}.yaml"
        if not spec.exists():
            continue
        success = yaml.safe_load(spec.read_text())["success"]
        if doc["success_criteria"] == success:
            out[path.stem] = doc
        elif (doc.get("judged_now") or {}).get("criteria") == success:
            out[path.stem] = {**doc, "controllers": doc["judged_now"]["controllers"]}
    return out


def sweep_blocks(docs: Path = SWEEPS) -> dict:
    """{block name: its text} of every docs/sweeps/NAME.json (block ``sweep_NAME``)."""
    return {f"sweep_{p.stem}": sweep_block(json.loads(p.read_text()), f"sweeps/{p.stem}.yaml")
            for p in sorted(Path(docs).glob("*.json"))}

"""A study's figures (matplotlib's Figure, no pyplot), from its trial records:

- ``history.png``: each trial's objective in trial order and the running best
  feasible one (infeasible trials hollow, failed ones marked at the bottom);
- ``gains.png``: the objective against each searched gain;
- ``pareto.png`` (with a constraint): the objective against the first
  constraint's statistic, the non-dominated feasible trials joined (the
  infeasible hollow, off the front): the front where the objective and the
  constrained quantity trade.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from ..sweep.figures import metric_label, parameter_label
from .objective import is_better


def _goal(spec) -> str:
    return spec.objective.goal if spec.objective.kind == "metric" else "maximize"


def _objective_label(spec) -> str:
    if spec.objective.kind == "metric":
        return f"{spec.objective.stat} of {metric_label(spec.objective.metric)}"
    return {"success_lower_bound": "success rate, Wilson 95 % lower bound",
            "success_rate": "success rate"}[spec.objective.kind]


def _split(records):
    ok = [r for r in records if r["state"] == "COMPLETE" and not math.isnan(r["objective"])]
    return ([r for r in ok if r["feasible"]], [r for r in ok if not r["feasible"]],
            [r for r in records if r not in ok])


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def plot_history(spec, records, path: Path) -> Path:
    fig = Figure(figsize=(7, 4))
    ax = fig.add_subplot()
    feasible, infeasible, failed = _split(records)
    ax.plot([r["trial"] for r in feasible], [r["objective"] for r in feasible], "o",
            color="tab:blue", label="trial (feasible)")
    if infeasible:
        ax.plot([r["trial"] for r in infeasible], [r["objective"] for r in infeasible],
                "o", mfc="none", color="tab:gray", label="trial (violates a constraint)")
    best, xs, ys = None, [], []
    for r in sorted(feasible, key=lambda r: r["trial"]):
        if best is None or is_better(r["objective"], best, _goal(spec)):
            best = r["objective"]
        xs.append(r["trial"])
        ys.append(best)
    if xs:
        ax.step(xs, ys, where="post", color="tab:red", label="best so far")
    rate = spec.objective.kind != "metric"
    if rate:
        # A success rate (or its lower bound) lies in [0, 1]: the axis too, so a study
        # whose trials all score 0 reads as that and not as points about a zero line.
        ax.set_ylim(0.0, 1.0)
    if failed:
        lo = ax.get_ylim()[0]
        ax.plot([r["trial"] for r in failed], [lo] * len(failed), "x", color="k",
                clip_on=False, label="failed (config refused it)")
    if rate and feasible and max(r["objective"] for r in feasible) == 0.0:
        ax.text(0.5, 0.5, "every feasible trial scored 0", transform=ax.transAxes,
                ha="center", va="center", fontsize=9, color="0.3")
    for line in ax.lines:
        line.set_clip_on(False)      # points on the axis's ends stay whole
    ax.set_xlabel("trial (Optuna number; 0: the preset's gains when in range)")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel(_objective_label(spec))
    ax.set_title(f"tune {spec.controller}: {spec.sweep.experiment}, "
                 f"{len(records)} trials x {spec.sweep.samples} samples")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_gains(spec, records, path: Path) -> Path:
    n = len(spec.gains)
    fig = Figure(figsize=(4 * min(n, 3), 3.4 * math.ceil(n / 3)))
    feasible, infeasible, _ = _split(records)
    for i, g in enumerate(spec.gains):
        ax = fig.add_subplot(math.ceil(n / 3), min(n, 3), i + 1)
        for group, style in ((feasible, {"color": "tab:blue"}),
                             (infeasible, {"color": "tab:gray", "mfc": "none"})):
            ax.plot([r[g.key] for r in group], [r["objective"] for r in group], "o",
                    **style)
        if g.kind == "loguniform":
            ax.set_xscale("log")
        ax.set_xlabel(parameter_label(g.key))
        ax.set_ylabel(_objective_label(spec) if i % 3 == 0 else "")
        ax.grid(alpha=0.3)
    fig.suptitle(f"tune {spec.controller}: objective against each gain "
                 "(hollow: violates a constraint)", fontsize=10)
    return _save(fig, path)


def pareto_front(points, goal: str) -> list[int]:
    """Indices of the points (x kept small, y by ``goal``) no other point dominates."""
    sign = -1.0 if goal == "maximize" else 1.0
    front = []
    for i, (x, y) in enumerate(points):
        dominated = any(xj <= x and sign * yj <= sign * y and (xj, yj) != (x, y)
                        for xj, yj in points)
        if not dominated:
            front.append(i)
    return front


def plot_pareto(spec, records, path: Path) -> Path:
    c = spec.constraints[0]
    key = f"constraint:{c.name}"
    done = [r for r in records if r["state"] == "COMPLETE" and not math.isnan(r["objective"])
            and not math.isnan(r[key])]
    fig = Figure(figsize=(6.5, 4.2))
    ax = fig.add_subplot()
    pts = [(r[key], r["objective"]) for r in done]
    ok = [p for p, r in zip(pts, done) if r["feasible"]]
    bad = [p for p, r in zip(pts, done) if not r["feasible"]]
    ax.plot([p[0] for p in ok], [p[1] for p in ok], "o", color="tab:blue", alpha=0.6,
            label="trial (feasible)")
    if bad:
        ax.plot([p[0] for p in bad], [p[1] for p in bad], "o", mfc="none", color="tab:gray",
                label="trial (violates a constraint)")
    # The front is the feasible trials' only: a trial past a bound is no trade on offer.
    front = sorted((ok[i] for i in pareto_front(ok, _goal(spec))), key=lambda p: p[0])
    if front:
        ax.plot(*np.asarray(front).T, "-s", color="tab:red", label="non-dominated, feasible")
    ax.axvline(c.value, color="k", ls="--", lw=1, label=f"constraint: {c.bound} {c.value:g}")
    xs = [p[0] for p in pts if p[0] > 0]
    if xs and min(xs) > 0 and max(xs) / min(xs) > 100:   # chattering spans decades
        ax.set_xscale("log")
    ax.set_xlabel(f"{c.stat} of {metric_label(c.metric)}")
    ax.set_ylabel(_objective_label(spec))
    ax.set_title(f"tune {spec.controller}: objective against {c.metric}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)

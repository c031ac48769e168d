"""The sweep's figures (matplotlib's Figure, no pyplot), into DIR/figures/:

- ``success_rate.png``: success rate per controller with Wilson 95 % intervals;
- ``metric_<name>.png``: each metric's distribution per controller;
- ``success_vs_<key>.png``: success rate against each sampled parameter,
  binned, one line per controller;
- ``robustness_map_<controller>.png``: with exactly two grid parameters, the
  success rate of every grid cell (a heatmap per controller).

Every axis names its metric or config key with its unit: a metric's from
its suffix (``_mm``, ``_rad``, ``_n``, ``_s``, ``_nm``) or ``METRIC_UNITS``,
a config key's from ``PARAMETER_UNITS``.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

from .results import metric_names
from .stats import numeric_values, wilson_interval

METRIC_SUFFIX_UNITS = (("_mm", "mm"), ("_rad", "rad"), ("_nm", "N m"), ("_n", "N"),
                       ("_s", "s"), ("_fraction", "fraction"))
# Metrics whose name carries no unit suffix (bh_drake/metrics.py).
METRIC_UNITS = {"torque_tv": "N m/s"}
# Units of the config keys a study samples (bh_drake/config.py); "-" = dimensionless.
PARAMETER_UNITS = {
    "duration": "s", "plant.time_step": "s", "hand.finger_resolution_hint": "m",
    "object.size": "m", "object.mass": "kg", "object.hydroelastic_modulus": "Pa",
    "object.friction": "-", "object.hunt_crossley_dissipation": "s/m",
    "object.relaxation_time": "s", "object.pedestal_height": "m",
    "object.resolution_hint": "m", "uncertainty.mass_scale": "x true mass",
    "disturbance.amplitude": "N m", "disturbance.frequency": "Hz",
    "joint_hosm.lam": "1/s", "joint_hosm.k": "1/s", "joint_hosm.alpha": "rad/s^2",
    # The adaptation's units for the super-twisting (for smc_adaptive one power of s less).
    "joint_hosm.adapt_boundary": "rad/s", "joint_hosm.adapt_rate": "rad/s^4",
    "joint_hosm.adapt_decay": "rad/s^4", "joint_hosm.alpha_max": "rad/s^3",
    "afim.kp0": "-", "afim.alpha1": "1/s", "afim.alpha2": "-",
    "joints.ramp_time": "s", "grasp.desired_force": "N", "grasp.pregrasp_gap": "m",
    "grasp.approach_time": "s", "grasp.settle_time": "s", "grasp.hold_time": "s",
    "grasp.stiffness_scale": "x true stiffness", "grasp.drop_distance": "m",
    "impedance.mass": "kg", "impedance.damping": "N s/m", "impedance.stiffness": "N/m",
    "manipulation.grasp_time": "s", "manipulation.lift": "m", "manipulation.roll": "rad",
    "manipulation.move_time": "s", "manipulation.hold_time": "s",
    "manipulation.lam": "1/s", "manipulation.k": "1/s", "manipulation.alpha": "m/s^2",
    "manipulation.alpha_rotation": "rad/s^2",
    "manipulation.object_mass_scale": "x true object mass",
}
MAX_BINS = 8


def metric_label(name: str) -> str:
    if name in METRIC_UNITS:
        return f"{name} ({METRIC_UNITS[name]})"
    for suffix, unit in METRIC_SUFFIX_UNITS:
        if name.endswith(suffix):
            return f"{name} ({unit})"
    return name


def parameter_label(key: str) -> str:
    unit = PARAMETER_UNITS.get(key)
    if unit is None and key.endswith("_time"):
        unit = "s"
    return f"{key} ({unit})" if unit else key


def file_part(name: str) -> str:
    return "".join(c if c.isalnum() or c in "_-" else "_" for c in name)


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def text_color(rgba) -> str:
    """Black or white, whichever reads better on the colour ``rgba``: by its
    relative luminance (WCAG 2, linearised sRGB), black above 0.179, where
    both give the same contrast."""
    lin = [c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4 for c in rgba[:3]]
    luminance = 0.2126 * lin[0] + 0.7152 * lin[1] + 0.0722 * lin[2]
    return "k" if luminance > 0.179 else "w"


def _draw_bound(ax, spec, metric: str) -> str:
    """Draws the spec's success bounds of ``metric`` (max and/or min) as lines;
    returns their words for the title (which covers no data, as a legend
    could). An ``equals`` bound (a flag) has no line."""
    bound = spec.success.get(metric, {})
    words = []
    for key, word in (("max", "<="), ("min", ">=")):
        if key in bound and np.isfinite(bound[key]) and \
                (ax.get_yscale() != "log" or bound[key] > 0):
            ax.axhline(bound[key], color="tab:red", ls="--", lw=1.0,
                       label=f"success: {word} {bound[key]:g}")
            words.append(f"{word} {bound[key]:g}")
    return f" (dashed: success if {' and '.join(words)})" if words else ""


def _success_counts(rows) -> tuple[int, int]:
    return int(rows["success"].fillna(False).astype(bool).sum()), int(len(rows))


def success_rate_figure(spec, df, path: Path) -> Path:
    fig = Figure(figsize=(max(4.0, 1.2 * len(spec.controllers) + 2), 3.6))
    ax = fig.subplots()
    for i, c in enumerate(spec.controllers):
        k, n = _success_counts(df[df["controller"] == c])
        lo, hi = wilson_interval(k, n)
        if n:
            rate = k / n
            ax.bar(i, rate, color="tab:blue", alpha=0.7)
            ax.errorbar(i, rate, yerr=[[max(0.0, rate - lo)], [max(0.0, hi - rate)]],
                        color="k", capsize=5)
        ax.annotate(f"{k}/{n}", (i, hi), textcoords="offset points", xytext=(0, 4),
                    ha="center", fontsize=8)
    ax.set_xticks(range(len(spec.controllers)), spec.controllers, rotation=15)
    ax.set_xlabel("controller")
    ax.set_ylabel("success rate (fraction, Wilson 95% interval)")
    ax.set_ylim(0, 1.12)
    ax.set_title(f"{spec.experiment}: success rate")
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)


def metric_figure(spec, df, metric: str, path: Path) -> Path | None:
    """Box plot (and the points) of ``metric`` per controller; None without values."""
    data = [numeric_values(df[df["controller"] == c][metric]) if metric in df else
            np.array([]) for c in spec.controllers]
    if not any(d.size for d in data):
        return None
    fig = Figure(figsize=(max(4.0, 1.2 * len(spec.controllers) + 2), 3.6))
    ax = fig.subplots()
    present = [i for i, d in enumerate(data) if d.size]
    ax.boxplot([data[i] for i in present], positions=present, widths=0.5)
    rng = np.random.default_rng(0)         # fixed jitter: the figure is reproducible
    for i in present:
        ax.plot(i + rng.uniform(-0.12, 0.12, data[i].size), data[i], ".", alpha=0.5,
                color="tab:blue")
    values = np.concatenate([data[i] for i in present])
    if values.min() > 0 and values.max() / values.min() > 1e3:
        ax.set_yscale("log")
    bound = _draw_bound(ax, spec, metric)
    ax.set_xticks(range(len(spec.controllers)), spec.controllers, rotation=15)
    ax.set_xlim(-0.6, len(spec.controllers) - 0.4)
    ax.set_xlabel("controller")
    ax.set_ylabel(metric_label(metric))
    ax.set_title(f"{spec.experiment}: {metric}{bound}", fontsize=10 if bound else 12)
    ax.grid(axis="y", alpha=0.3)
    return _save(fig, path)


def _bins(p, values) -> tuple[list, list]:
    """(bin labels or centres, bin index of each value) of one parameter:
    its listed values (grid, choice, or few distinct ones), else up to
    MAX_BINS equal bins (log-spaced for loguniform)."""
    values = list(values)
    distinct = list(p.values) if p.kind in ("grid", "choice") else sorted(set(values))
    if p.kind in ("grid", "choice") or len(distinct) <= MAX_BINS:
        index = {v: i for i, v in enumerate(distinct)}
        return distinct, [index.get(v, -1) for v in values]
    x = np.asarray(values, dtype=float)
    log = p.kind == "loguniform" and x.min() > 0
    t = np.log(x) if log else x
    edges = np.linspace(t.min(), t.max(), MAX_BINS + 1)
    idx = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, MAX_BINS - 1)
    centres = (edges[:-1] + edges[1:]) / 2
    return list(np.exp(centres) if log else centres), list(idx)


def _is_numeric(labels) -> bool:
    return all(isinstance(v, (int, float, np.integer, np.floating)) and
               not isinstance(v, (bool, np.bool_)) for v in labels)


def success_vs_parameter_figure(spec, df, p, path: Path) -> Path:
    labels, idx = _bins(p, df[p.key]) if len(df) else (list(p.values), [])
    idx = np.asarray(idx, dtype=int)
    numeric = _is_numeric(labels)
    x = np.asarray(labels, dtype=float) if numeric else np.arange(len(labels))
    fig = Figure(figsize=(6, 3.8))
    ax = fig.subplots()
    for c in spec.controllers:
        mask = (df["controller"] == c).to_numpy() if len(df) else np.zeros(0, bool)
        rates, lows, highs = [], [], []
        for b in range(len(labels)):
            k, n = _success_counts(df[mask & (idx == b)]) if len(df) else (0, 0)
            lo, hi = wilson_interval(k, n)
            rates.append(k / n if n else np.nan)
            lows.append(lo)
            highs.append(hi)
        line, = ax.plot(x, rates, "o-", label=c)
        ax.fill_between(x, lows, highs, color=line.get_color(), alpha=0.12)
    if not numeric:
        ax.set_xticks(x, [str(v) for v in labels])
    elif p.kind == "loguniform" or (p.kind == "grid" and _geometric(x)):
        ax.set_xscale("log")
        _log_ticks(ax, x)
    ax.set_xlabel(parameter_label(p.key))
    ax.set_ylabel("success rate (fraction)")
    ax.set_ylim(-0.05, 1.05)
    ax.set_title(f"success vs {p.key} ({p.kind}; band: Wilson 95%)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def _log_ticks(ax, x) -> None:
    """Readable ticks on a log x axis: 1, 2 and 5 x each decade over wide
    ranges, five geometric steps (2 significant digits) over narrow ones; the
    default labels every minor tick of a sub-decade range and they overlap."""
    lo, hi = np.nanmin(x), np.nanmax(x)
    if np.log10(hi / lo) > 1.5:
        ax.xaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
    else:
        ax.xaxis.set_major_locator(FixedLocator([float(f"{v:.2g}")
                                                 for v in np.geomspace(lo, hi, 5)]))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _geometric(x) -> bool:
    if x.size < 3 or x.min() <= 0:
        return False
    r = x[1:] / x[:-1]
    return bool(np.allclose(r, r[0], rtol=1e-6) and r[0] > 1.5)


def robustness_map_figure(spec, df, controller: str, path: Path) -> Path:
    """Success rate of each cell of the two grid parameters (rows: the first)."""
    gy, gx = spec.grid
    rows = df[df["controller"] == controller]
    rate = np.full((len(gy.values), len(gx.values)), np.nan)
    text = {}
    for i, vy in enumerate(gy.values):
        for j, vx in enumerate(gx.values):
            k, n = _success_counts(rows[(rows[gy.key] == vy) & (rows[gx.key] == vx)])
            rate[i, j] = k / n if n else np.nan
            text[i, j] = f"{k}/{n}"
    fig = Figure(figsize=(1.1 * len(gx.values) + 3, 0.7 * len(gy.values) + 2.2))
    ax = fig.subplots()
    im = ax.imshow(rate, origin="lower", vmin=0, vmax=1, cmap="RdYlGn", aspect="auto")
    for (i, j), t in text.items():
        # An empty cell (no runs, NaN) shows the white axes behind it.
        back = (1.0, 1.0, 1.0) if np.isnan(rate[i, j]) else im.cmap(im.norm(rate[i, j]))
        ax.text(j, i, t, ha="center", va="center", fontsize=7, color=text_color(back))
    ax.set_xticks(range(len(gx.values)), [f"{v:g}" if _is_numeric([v]) else str(v)
                                          for v in gx.values])
    ax.set_yticks(range(len(gy.values)), [f"{v:g}" if _is_numeric([v]) else str(v)
                                          for v in gy.values])
    ax.set_xlabel(parameter_label(gx.key))
    ax.set_ylabel(parameter_label(gy.key))
    ax.set_title(f"robustness map: {controller} (successes/runs per cell)")
    fig.colorbar(im, ax=ax, label="success rate (fraction)")
    return _save(fig, path)


def write_figures(spec, df, folder: Path) -> list[Path]:
    """Every figure of the sweep into ``folder`` (old ones replaced); their paths."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for old in folder.glob("*.png"):
        old.unlink()
    paths = [success_rate_figure(spec, df, folder / "success_rate.png")]
    for m in metric_names(spec.experiment):
        paths.append(metric_figure(spec, df, m, folder / f"metric_{file_part(m)}.png"))
    for p in spec.parameters:
        paths.append(success_vs_parameter_figure(
            spec, df, p, folder / f"success_vs_{file_part(p.key)}.png"))
    if len(spec.grid) == 2:
        for c in spec.controllers:
            paths.append(robustness_map_figure(
                spec, df, c, folder / f"robustness_map_{file_part(c)}.png"))
    return [p for p in paths if p is not None]


"""Figures of the paper, drawn from logs only (matplotlib, Agg backend)."""
from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
# Figure without pyplot: no backend is chosen or changed, so importing this
# module leaves a notebook's inline backend (and a headless CI) alone.
from matplotlib import colormaps
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from . import registry
from .metrics import finger_force_errors


# Chattering torque switches sign every plant step: drawn as a line at a few
# samples per pixel it renders as a solid block whose real dips in amplitude
# (SMC's F3 drops from 1.85 to 1.1 N m for ~25 ms at a time) show as white gaps
# that read as missing data. It is drawn as its range (a band) and mean over
# this many runs of samples per panel, about one a pixel.
ENVELOPE_BINS = 600


def save(fig, path: Path) -> Path:
    # A figure with its own layout engine (constrained: legends outside the axes,
    # aligned y labels) is laid out by it; tight_layout would replace it.
    if fig.get_layout_engine() is None:
        fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _style(space: str, name: str) -> dict:
    """Line style and legend label of a controller, from the registry."""
    color, ls = registry.style(space, name)
    return {"color": color, "ls": ls, "label": registry.label(space, name)}


def compared(space: str, names) -> str:
    """"HOSM vs SMC vs CTC": what a figure draws, named as in its legend."""
    return " vs ".join(registry.label(space, n) for n in names) or "no run"


def _title(fig, axes, text: str) -> None:
    # Long comparisons (five laws and a plug-in) wrap rather than run off the figure.
    chars = int(10.5 * fig.get_figwidth())     # about a line of 10 pt text
    axes[0].set_title("\n".join(textwrap.wrap(text, chars)), fontsize=10)


def _panels(n: int, height: float, width: float = 7.0):
    fig = Figure(figsize=(width, height), layout="constrained")
    return fig, np.atleast_1d(fig.subplots(n, 1, sharex=True))


def _legend_below(fig, axes, ncol: int = 3) -> None:
    """One legend under the axes (the lines fill them: no corner is free)."""
    handles, labels = axes[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=min(ncol, len(handles)),
                   fontsize=8)


def _say_missing(ax, missing: dict, space: str, empty: bool, what: str = "not drawn") -> None:
    """Names the runs not drawn, with why ({name: reason}): a legend entry (the
    legend is beside the data, so the note covers none) or, when no run is
    drawn (``empty``), a box in the middle of ``ax``."""
    if not missing:
        return
    text = f"{what}: " + "; ".join(f"{registry.label(space, n)} ({why})"
                                   for n, why in missing.items())
    if not empty:
        ax.plot([], [], ls="none", label="\n".join(textwrap.wrap(text, 70)))
    else:
        ax.text(0.5, 0.5, "\n".join(textwrap.wrap(text, 80)), transform=ax.transAxes,
                ha="center", va="center", fontsize=8,
                bbox={"facecolor": "w", "edgecolor": "0.6", "alpha": 0.9})


def _finish(fig, axes, title: str, xlabel: str, path: Path) -> Path:
    _title(fig, axes, title)
    axes[-1].set_xlabel(xlabel)
    fig.align_ylabels(axes)
    _legend_below(fig, axes)
    return save(fig, path)


def _joint_panels(runs, q_target, joints, title, path: Path):
    """A panel per joint of ``joints`` ((index into q, name) pairs)."""
    fig, axes = _panels(len(joints), 2.2 * len(joints) + 0.6)
    for ax, (j, name) in zip(axes, joints):
        for ctrl, run in runs.items():
            ax.plot(run.t, run.q[:, j], **_style("joint", ctrl))
        ax.axhline(q_target[j], color="k", lw=0.8, ls=":", label="target")
        ax.set_ylabel(f"{name} (rad)")
        ax.grid(alpha=0.3)
    _say_missing(axes[0], {} if runs else {"joints.controllers": "empty"}, "joint", not runs)
    return _finish(fig, axes, f"{title}, {compared('joint', runs)}", "time (s)", path)


def fig3(runs, q_target, out: Path, figure_joints: dict):
    """Fig 3: the first finger's spread and each finger's proximal joint, every
    run (``figure_joints``: Hand.figure_joints())."""
    spread = "spread and " if figure_joints["fig3_spread"] else ""
    return _joint_panels(runs, q_target, figure_joints["fig3"],
                         f"Fig 3: {spread}proximal joints", out / "fig3_joint_q2_sp1.png")


def fig4(runs, q_target, out: Path, figure_joints: dict):
    """Fig 4: the second finger's spread and each finger's distal joint, every run."""
    spread = "spread and " if figure_joints["fig4_spread"] else ""
    return _joint_panels(runs, q_target, figure_joints["fig4"],
                         f"Fig 4: {spread}distal joints", out / "fig4_joint_q3_sp2.png")


def envelope(t, y, bins: int = ENVELOPE_BINS):
    """(bin mid-times, min, max, mean) of ``y`` over about ``bins`` equal runs of
    samples (a short last run merged into the one before). The mean is of the
    two-step averages (y_k + y_k+1) / 2: a sign flip every step cancels in
    each, so a bin of odd length does not leave a mean that flips too."""
    t, y = np.asarray(t), np.asarray(y)
    width = max(1, round(t.size / bins))
    start = np.arange(0, t.size, width)
    if start.size > 1 and t.size - start[-1] < width:
        start = start[:-1]
    count = np.diff(np.append(start, t.size))
    pairs = (y[:-1] + y[1:]) / 2 if y.size > 1 else y
    pairs = np.append(pairs, pairs[-1:])
    mid = np.add.reduceat(t, start) / count
    return (mid, np.minimum.reduceat(y, start), np.maximum.reduceat(y, start),
            np.add.reduceat(pairs, start) / count)


def _torque_band(ax, run, j: int, name: str, color: str) -> None:
    mid, lo, hi, mean = envelope(run.t, run.tau[:, j])
    ax.fill_between(mid, lo, hi, color=color, alpha=0.35, lw=0)
    width = (mid[1] - mid[0]) if mid.size > 1 else 0.0
    ax.plot(mid, mean, color=color, lw=0.9, label=f"{name} (band: range, line: mean, "
            f"over each {1e3 * width:.2g} ms)")


FIG5_PAPER = ("smc", "hosm")      # the paper's Fig 5 compares these two


def fig5(runs, out: Path, figure_joints: dict):
    """Fig 5: one finger's joint torques (Hand.figure_joints()'s fig5, the
    finger fig5_finger) of every run, a panel each
    with its own torque scale so the HOSM torque's shape is visible (the TV in
    the titles compares them). The paper's figure is SMC vs HOSM on F3: one of
    them not run is said."""
    names = list(runs)
    joints, finger = figure_joints["fig5"], figure_joints["fig5_finger"]
    fig, axes = _panels(max(1, len(names)), 1.9 * max(1, len(names)) + 1.0)
    colors = colormaps["tab10"].colors
    for ax, ctrl in zip(axes, names):
        run = runs[ctrl]
        for (j, name), color in zip(joints, colors):
            _torque_band(ax, run, j, name, color)
        tv = run.metrics.get("torque_tv", float("nan"))
        ax.set_title(f"{registry.label('joint', ctrl)}: {finger} joint torque "
                     f"(torque TV {tv:.3g} N m/s, all joints)", fontsize=9)
        ax.set_ylabel("torque (N m)")
        ax.grid(alpha=0.3)
    not_run = {c: "not in joints.controllers" for c in FIG5_PAPER if c not in runs}
    _say_missing(axes[0], not_run, "joint", not names, what="not run")
    fig.suptitle(f"Fig 5: {finger} joint torques, {compared('joint', names)}"
                 + (" (the paper compares SMC and HOSM)" if not_run else ""), fontsize=10)
    axes[-1].set_xlabel("time (s)")
    fig.align_ylabels(axes)
    _legend_below(fig, axes, ncol=1)
    return save(fig, out / "fig5_f3_torque_smc_vs_hosm.png")


def _object_hold_start(runs):
    """When the first run's phase log reaches phase 2 (the object controller
    takes the object over; s), or None."""
    for run in runs.values():
        phase = getattr(run, "phase", None)
        if phase is not None and len(phase) and (np.asarray(phase) >= 2).any():
            return float(run.t[np.argmax(np.asarray(phase) >= 2)])
    return None


def _finger_label(i: int, name: str) -> str:
    """F1, F2, ... (the paper's), and the hand's name of the finger if it is another."""
    return f"F{i + 1}" if name.lower() in ("", f"f{i + 1}") else f"F{i + 1} ({name})"


def fig8(runs, setup, out: Path, finger_names=()):
    """Fig 8: normal contact force of each finger vs time for each grasp law,
    each finger's target F_d,i, the object controller's hold on the support
    (phase 2) and the pedestal's withdrawal marked; each
    panel's legend (right of it) gives each law's |F_n - F_d| of that finger in
    force_ss_error_n (bh_drake.metrics.finger_force_errors, over the grip law's
    window: the metric's max is over these). Finger i is F_i, the paper's name,
    with the hand's name for it when that says more (``finger_names``)."""
    n = len(setup.force_targets)                   # one panel per finger
    names = [_finger_label(i, finger_names[i] if i < len(finger_names) else "")
             for i in range(n)]
    fig, axes = _panels(n, 8.0 * n / 3, width=10.0)
    for i, ax in enumerate(axes):
        for name, run in runs.items():
            style = _style("grasp", name)
            t = run.t - setup.t_grasp
            keep = t >= -0.05
            hold = run.t < getattr(run, "force_window_end", setup.t_withdraw)
            err = finger_force_errors(run.t[hold], run.normal_forces[hold],
                                      setup.force_targets, setup.t_grasp)[i]
            style["label"] += f"\n(force_ss_error_n, {names[i]}: {err:.4g} N)"
            status = getattr(run, "status", None)
            if status is not None and not status.ok:    # its line ends where it stopped
                style["label"] += "\n" + "\n".join(textwrap.wrap(
                    f"stopped early: {status.message}", 34))
            ax.plot(t[keep], run.normal_forces[keep, i], lw=1.2, **style)
        ax.axhline(setup.force_targets[i], color="k", ls=":", lw=0.9,
                   label=f"target {setup.force_targets[i]:.3g} N")
        t_end = max([r.t[-1] for r in runs.values() if r.t.size] or [setup.t_withdraw])
        t_hold = _object_hold_start(runs)
        if t_hold is not None and t_hold < setup.t_withdraw:
            # The object controller holds the object while the pedestal still bears it:
            # it pushes against a support its model lacks, and the forces chatter.
            ax.axvspan(t_hold - setup.t_grasp, setup.t_withdraw - setup.t_grasp,
                       color="#fde9c9", zorder=0, label="object controller holds,\n"
                       "pedestal still up (phase 2)")
        ax.axvspan(setup.t_withdraw - setup.t_grasp, t_end - setup.t_grasp,
                   color="0.92", zorder=0, label="pedestal withdrawn")
        ax.set_ylabel(f"{names[i]} normal force (N)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    _say_missing(axes[0], {} if runs else {"grasp.controllers": "empty"}, "grasp", not runs)
    _title(fig, axes, f"Fig 8: normal contact forces ({setup.plan.geometry} grasp), "
           f"{compared('grasp', runs)}")
    axes[-1].set_xlabel("time since force control started (s)")
    fig.align_ylabels(axes)
    return save(fig, out / "fig8_normal_forces_afim_vs_imc.png")


def _error_panels(runs, key, scale, unit, title, fname, out: Path):
    fig, axes = _panels(3, 7.0)
    # A run that stopped before the manipulate phase has no window to draw.
    drawn = {n: r for n, r in runs.items() if r.t.size}
    missing = {n: "stopped before the manipulate phase: " + (r.status.message or "no data")
               for n, r in runs.items() if n not in drawn}
    for i, (ax, axis) in enumerate(zip(axes, "xyz")):
        for name, run in drawn.items():
            ax.plot(run.t - run.t[0], scale * getattr(run, key)[:, i], lw=1.2,
                    **_style("object", name))
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(f"{axis} error ({unit})")
        ax.grid(alpha=0.3)
    _say_missing(axes[0], missing if runs else {"manipulation.controllers": "empty"},
                 "object", not drawn)
    what = compared("object", drawn) if drawn else "no law reached the manipulate phase"
    return _finish(fig, axes, f"{title}, {what}",
                   "time since the manipulate phase started (s)", out / fname)


def fig6(runs, out: Path):
    """Fig 6: object position error per W axis, every law that reached the phase."""
    return _error_panels(runs, "e_p", 1e3, "mm", "Fig 6: object position error",
                         "fig6_object_position_error.png", out)


def fig7(runs, out: Path):
    """Fig 7: object orientation error per W axis (rotation vector of R R_d^T)."""
    return _error_panels(runs, "e_R", 1.0, "rad",
                         "Fig 7: object orientation error (rotation vector)",
                         "fig7_object_orientation_error.png", out)


PHASE_SHADES = (("approach", "0.95"), ("grasp", "0.88"), ("manipulate", "0.8"))


def _phase_key(fig, handles) -> None:
    fig.legend(handles=handles + [Patch(color=c, label=name) for name, c in PHASE_SHADES],
               loc="upper center", ncol=5, fontsize=8, bbox_to_anchor=(0.5, 0.985),
               frameon=False)


def pipeline_overview(run, out: Path, joint_names):
    """The pipeline in one figure: phases shaded (keyed above); joint angles
    (``joint_names``, the hand's, in q's order), normal forces and the object's
    height against the object law's latched pose (the reference of
    ``pos_final_mm``, metrics.object_tracking_errors) over time."""
    t = run.t
    fig = Figure(figsize=(8, 8))
    axes = fig.subplots(3, 1, sharex=True)
    bounds = [0.0, run.setup.t_grasp, run.setup.t_manip, t[-1]]
    t_takeover = run.setup.takeover(True)
    for ax in axes:
        ax.axvline(run.setup.t_withdraw_manipulate, color="0.4", ls="--", lw=0.8)
        ax.axvline(t_takeover, color="0.4", ls="-.", lw=0.8)
        for (a, b), (_, shade) in zip(zip(bounds[:-1], bounds[1:]), PHASE_SHADES):
            ax.axvspan(a, b, color=shade, zorder=0)
        ax.grid(alpha=0.3)
    for j, name in enumerate(joint_names):
        axes[0].plot(t, run.hand_state[:, j], lw=1, label=name)
    axes[0].set_ylabel("joint angle (rad)")
    axes[0].legend(ncol=2, fontsize=7, loc="center right")
    # Equal targets give equal forces: the earlier finger drawn wider, so both show.
    for i in range(run.normal_forces.shape[1]):
        line, = axes[1].plot(t, run.normal_forces[:, i], label=f"F{i + 1}",
                             lw=2.4 - 0.7 * i, alpha=0.9, zorder=3 + i)
        axes[1].axhline(run.setup.force_targets[i], color=line.get_color(), ls=":", lw=0.9)
    axes[1].plot([], [], "k:", lw=0.9, label="targets")
    axes[1].set_ylabel("normal force (N)")
    axes[1].legend(fontsize=8, loc="lower right")
    i0 = int(np.argmax(t >= t_takeover - 1e-9))
    axes[2].plot(t, 1e3 * (run.object_state[:, 6] - run.object_state[i0, 6]),
                 label="object z - z at the takeover")
    axes[2].plot(t[i0:], 1e3 * run.desired_motion[i0:, 2], ls="--", label="desired lift")
    axes[2].set_ylabel("height (mm)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(fontsize=8, loc="upper left")
    _phase_key(fig, [Line2D([], [], color="0.4", ls="-.", lw=0.8,
                            label="object law takes over"),
                     Line2D([], [], color="0.4", ls="--", lw=0.8, label="pedestal withdrawn")])
    fig.suptitle("Pipeline: approach, grasp (AFIM), manipulate (object HOSM)", fontsize=10,
                 y=0.955)
    fig.tight_layout(rect=(0, 0, 1, 0.93))
    fig.savefig(out / "pipeline_overview.png", dpi=110)
    return out / "pipeline_overview.png"


def envelope_heatmaps(doc: dict, out: Path) -> Path:
    """The joint envelope: final error (log colour, value in each cell) of each
    controller over model mass scale x disturbance frequency; cells where HOSM
    misses its targets are framed."""
    names = list(doc["final_error_rad"])
    fig = Figure(figsize=(3.4 * len(names), 3.6))
    axes = fig.subplots(1, len(names), sharey=True)
    norm = LogNorm(1e-5, 0.3)
    for ax, name in zip(axes, names):
        err = np.array(doc["final_error_rad"][name])
        im = ax.imshow(err, origin="lower", cmap="viridis", norm=norm, aspect="auto")
        for (i, j), v in np.ndenumerate(err):
            ax.text(j, i, f"{v:.1e}", ha="center", va="center", fontsize=6,
                    color="w" if v < 3e-3 else "k")
        ax.set_xticks(range(len(doc["frequencies_hz"])), [f"{f:g}" for f in doc["frequencies_hz"]])
        ax.set_yticks(range(len(doc["mass_scales"])), [f"{m:g}" for m in doc["mass_scales"]])
        ax.set_xlabel("disturbance frequency (Hz)")
        ax.set_title(registry.label("joint", name), fontsize=9)
    axes[0].set_ylabel("model mass scale")
    fig.subplots_adjust(left=0.05, right=0.9, bottom=0.17, top=0.85, wspace=0.08)
    fig.colorbar(im, cax=fig.add_axes([0.92, 0.17, 0.012, 0.68]), label="final error (rad)")
    fig.suptitle(f"Joint tracking envelope at {doc['amplitude_nm']} N m: final error "
                 f"(target < {doc['targets']['final_error_rad']:g} rad)", fontsize=10)
    fig.savefig(out / "fig_envelope_final_error.png", dpi=110)
    return out / "fig_envelope_final_error.png"


def gain_study(doc: dict, out: Path) -> Path:
    """Final error against torque TV for each law over its robust-term gains
    (marker size grows with alpha), each law's best point within the chattering
    budget labelled with its alpha."""
    fig = Figure(figsize=(7.0, 4.8))
    ax = fig.subplots()
    alphas = np.asarray(doc["alphas"], dtype=float)
    sizes = np.interp(np.log(alphas), np.log(alphas[[0, -1]]), [12, 70])
    best = doc.get("best_within_budget", {})
    for k, (law, points) in enumerate(doc["laws"].items()):
        tv = [p["torque_tv"] for p in points]
        err = [p["final_error_rad"] for p in points]
        style = _style("joint", law)
        ax.loglog(tv, err, lw=1.2, **style)
        ax.scatter(tv, err, s=sizes[:len(points)], color=style.get("color"), zorder=3)
        b = best.get(law)
        if b:
            ax.annotate(f"alpha {b['alpha']:.3g}", (b["torque_tv"], b["final_error_rad"]),
                        fontsize=7, color=style.get("color"), textcoords="offset points",
                        xytext=(8, -14 + 12 * k), arrowprops={"arrowstyle": "-", "lw": 0.6,
                                                               "color": style.get("color")})
    ax.axvline(doc["tv_budget"], color="k", ls=":", lw=0.9, label="chattering budget")
    ax.set_xlabel("torque total variation (N m/s)")
    ax.set_ylabel("final error (rad)")
    ax.set_title(f"Each law over its robust-term gain alpha, {alphas[0]:g} to {alphas[-1]:g} "
                 "rad/s^2 (larger marker: larger alpha;\nlabelled: the best within the budget; "
                 "for the adaptive HOSM alpha is its gain's floor)", fontsize=9)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper left")
    return save(fig, out / "fig_gain_study.png")


def _loop_grid(doc: dict, config: str, experiment: str, controller: str):
    """(error / tolerance over periods x delays, cells where the claim fails,
    cells whose run stopped: the object dropped or the run diverged). A stopped
    run's error is the error until it stopped, so the map leaves it uncoloured."""
    key, tol = (("force_ss_error_rel", doc["force_tolerance"]) if experiment == "grasp"
                else ("final_error_rad", doc["joint_tolerance_rad"]))
    periods, delays = doc["periods_ms"], doc["delays_ms"]
    grid, fails, stopped = np.full((len(periods), len(delays)), np.nan), [], []
    for r in doc["rows"]:
        if (r["config"], r["experiment"], r["controller"]) == (config, experiment, controller):
            i, j = periods.index(r["period_ms"]), delays.index(r["delay_ms"])
            if r.get("object_dropped") or not r["ok"] or r[key] is None:
                stopped.append((i, j))
                continue
            grid[i, j] = r[key] / tol
            if not r["holds"]:
                fails.append((i, j))
    return grid, fails, stopped


# Grey where a run stopped: its error is not comparable with a finished run's.
LOOP_CMAP = colormaps["viridis"].with_extremes(bad="0.8")


def loop_study_figure(doc: dict, path: Path) -> Path:
    """The period x delay map (bh_drake.hardware.study): a row of panels per
    config, one per controller, each cell the run's error against its tolerance
    (grasp: the force error as a share of F_d; joints: the final error in rad),
    a cross where the claim fails; a blank panel: not run on that config."""
    laws = sorted({(r["experiment"], r["controller"]) for r in doc["rows"]})
    periods, delays = doc["periods_ms"], doc["delays_ms"]
    fig = Figure(figsize=(2.4 * len(laws) + 0.8, 2.5 * len(doc["configs"]) + 0.6))
    axes = np.atleast_2d(fig.subplots(len(doc["configs"]), len(laws), sharex=True,
                                      sharey=True, squeeze=False))
    image = None
    for row, config in zip(axes, doc["configs"]):
        for ax, (experiment, controller) in zip(row, laws):
            grid, fails, stopped = _loop_grid(doc, config, experiment, controller)
            ax.set_title(f"{experiment} {controller} ({config})", fontsize=8)
            if np.all(np.isnan(grid)) and not stopped:
                ax.set_axis_off()
                continue
            image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", cmap=LOOP_CMAP,
                              norm=LogNorm(1e-2, 1e2), aspect="auto")
            for i, j in fails:
                ax.text(j, i, "x", ha="center", va="center", color="w", fontsize=11)
            for i, j in stopped:
                ax.text(j, i, "drop" if experiment == "grasp" else "stop", ha="center",
                        va="center", color="k", fontsize=7)
            ax.set_xticks(range(len(delays)), [f"{d:g}" for d in delays])
            ax.set_yticks(range(len(periods)), [f"{p:g}" for p in periods])
        row[0].set_ylabel("control period (ms)")
    for ax in axes[-1]:
        ax.set_xlabel("delay (ms)")
    fig.suptitle("Error / tolerance over control period x delay (x: the claim fails; grey: "
                 "the run stopped, drop: the object dropped)", fontsize=9)
    fig.subplots_adjust(left=0.06, right=0.92, bottom=0.12, top=0.86, wspace=0.12,
                        hspace=0.35)
    if image is not None:
        bar = fig.colorbar(image, cax=fig.add_axes((0.935, 0.12, 0.01, 0.74)), extend="both")
        bar.set_label("error / tolerance", fontsize=8)
    fig.savefig(path, dpi=110)
    return path

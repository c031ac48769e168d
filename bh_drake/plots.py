"""Figures of the paper, drawn from logs only (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
# Figure without pyplot: no backend is chosen or changed, so importing this
# module leaves a notebook's inline backend (and a headless CI) alone.
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from . import registry
from .kinematics import JOINT_NAMES
from .metrics import settled_forces


def save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _style(space: str, name: str) -> dict:
    """Line style and legend label of a controller, from the registry."""
    color, ls = registry.style(space, name)
    return {"color": color, "ls": ls, "label": registry.label(space, name)}


def _panels(n: int, height: float):
    fig = Figure(figsize=(7, height))
    return fig, fig.subplots(n, 1, sharex=True)


def _finish(fig, axes, title: str, xlabel: str, path: Path, legend_loc: str) -> Path:
    if axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(loc=legend_loc, fontsize=8)
    else:
        axes[0].text(0.5, 0.5, "no run reached this phase", transform=axes[0].transAxes,
                     ha="center", va="center")
    axes[0].set_title(title)
    axes[-1].set_xlabel(xlabel)
    fig.align_ylabels(axes)
    return save(fig, path)


def _joint_panels(runs, q_target, joints, title, path: Path):
    fig, axes = _panels(len(joints), 2.2 * len(joints))
    for ax, name in zip(axes, joints):
        j = JOINT_NAMES.index(name)
        for ctrl, run in runs.items():
            ax.plot(run.t, run.q[:, j], **_style("joint", ctrl))
        ax.axhline(q_target[j], color="k", lw=0.8, ls=":", label="target")
        ax.set_ylabel(f"{name} (rad)")
        ax.grid(alpha=0.3)
    return _finish(fig, axes, title, "time (s)", path, "lower right")


def fig3(runs, q_target, out: Path):
    """Fig 3: the first revolute joint q2 of all fingers and F1's spread."""
    return _joint_panels(runs, q_target, ["f1_spread", "f1_proximal", "f2_proximal",
                                          "f3_proximal"],
                         "Fig 3: spread sp1 and proximal q2, HOSM vs CTC",
                         out / "fig3_joint_q2_sp1.png")


def fig4(runs, q_target, out: Path):
    """Fig 4: the second revolute joint q3 of all fingers and F2's spread."""
    return _joint_panels(runs, q_target, ["f2_spread", "f1_distal", "f2_distal",
                                          "f3_distal"],
                         "Fig 4: spread sp2 and distal q3, HOSM vs CTC",
                         out / "fig4_joint_q3_sp2.png")


def fig5(runs, out: Path):
    """Fig 5: F3's joint torques, SMC (top) and HOSM (bottom); each panel has its own
    torque scale so the HOSM torque's shape is visible (the TV in the titles compares them)."""
    fig = Figure(figsize=(7, 5))
    axes = fig.subplots(2, 1, sharex=True)
    for ax, ctrl in zip(axes, ("smc", "hosm")):
        run = runs[ctrl]
        for name, color in (("f3_proximal", "tab:blue"), ("f3_distal", "tab:green")):
            j = JOINT_NAMES.index(name)
            ax.plot(run.t, run.tau[:, j], color=color, lw=0.8, label=name)
        ax.set_title(f"{registry.label('joint', ctrl)}: F3 joint torque "
                     f"(torque TV {run.metrics['torque_tv']:.3g} N m/s, all joints)")
        ax.set_ylabel("torque (N m)")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s)")
    return save(fig, out / "fig5_f3_torque_smc_vs_hosm.png")


def fig8(runs, out: Path):
    """Fig 8: normal contact force of each finger vs time for each grasp law,
    each finger's target F_d,i and the pedestal's withdrawal marked; the legend
    gives each law's steady-state error over the supported hold."""
    fig = Figure(figsize=(7, 7.5))
    axes = fig.subplots(3, 1, sharex=True)
    any_run = next(iter(runs.values()))
    setup = any_run.setup
    for i, ax in enumerate(axes):
        for name, run in runs.items():
            style = _style("grasp", name)
            t = run.t - setup.t_grasp
            keep = t >= -0.05
            hold = run.t < setup.t_withdraw
            err = abs(settled_forces(run.t[hold], run.normal_forces[hold], setup.t_grasp)[i]
                      - setup.force_targets[i])
            style["label"] += f" (steady-state error {err:.3g} N)"
            ax.plot(t[keep], run.normal_forces[keep, i], lw=1.2, **style)
        ax.axhline(setup.force_targets[i], color="k", ls=":", lw=0.9,
                   label=f"target {setup.force_targets[i]:.3g} N")
        ax.axvspan(setup.t_withdraw - setup.t_grasp, any_run.t[-1] - setup.t_grasp,
                   color="0.92", zorder=0, label="pedestal withdrawn")
        ax.set_ylabel(f"F{i + 1} normal force (N)")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower right", fontsize=7)
    axes[0].set_title(f"Fig 8: normal contact forces ({setup.plan.geometry} grasp)")
    axes[-1].set_xlabel("time since force control started (s)")
    return save(fig, out / "fig8_normal_forces_afim_vs_imc.png")


def _error_panels(runs, key, scale, unit, title, fname, out: Path):
    fig, axes = _panels(3, 6.5)
    for i, (ax, axis) in enumerate(zip(axes, "xyz")):
        for name, run in runs.items():
            if run.t.size == 0:         # stopped before the manipulate phase
                continue
            ax.plot(run.t - run.t[0], scale * getattr(run, key)[:, i], lw=1.2,
                    **_style("object", name))
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_ylabel(f"{axis} error ({unit})")
        ax.grid(alpha=0.3)
    return _finish(fig, axes, title, "time since the manipulate phase started (s)",
                   out / fname, "upper right")


def fig6(runs, out: Path):
    """Fig 6: object position error per W axis, HOSM vs CTC."""
    return _error_panels(runs, "e_p", 1e3, "mm",
                         "Fig 6: object position error, HOSM vs CTC",
                         "fig6_object_position_error.png", out)


def fig7(runs, out: Path):
    """Fig 7: object orientation error per W axis (rotation vector of R R_d^T)."""
    return _error_panels(runs, "e_R", 1.0, "rad",
                         "Fig 7: object orientation error (rotation vector), HOSM vs CTC",
                         "fig7_object_orientation_error.png", out)


def pipeline_overview(run, out: Path):
    """The pipeline in one figure: phases shaded; joint angles, normal forces and
    the object's height over time."""
    t = run.t
    fig = Figure(figsize=(8, 7.5))
    axes = fig.subplots(3, 1, sharex=True)
    bounds = [0.0, run.setup.t_grasp, run.setup.t_manip, t[-1]]
    for ax in axes:
        ax.axvline(run.setup.t_withdraw_manipulate, color="0.4", ls="--", lw=0.8)
    for ax in axes:
        for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
            ax.axvspan(a, b, color=("0.95", "0.88", "0.8")[k], zorder=0)
        ax.grid(alpha=0.3)
    for j, name in enumerate(JOINT_NAMES):
        axes[0].plot(t, run.hand_state[:, j], lw=1, label=name)
    axes[0].set_ylabel("joint angle (rad)")
    axes[0].legend(ncol=2, fontsize=7, loc="center right")
    axes[0].set_title("Pipeline: approach | grasp (AFIM; dashed: pedestal withdrawn) | "
                      "manipulate (object HOSM)", fontsize=9)
    for i in range(3):
        line, = axes[1].plot(t, run.normal_forces[:, i], lw=1, label=f"F{i + 1}")
        axes[1].axhline(run.setup.force_targets[i], color=line.get_color(), ls=":", lw=0.9)
    axes[1].plot([], [], "k:", lw=0.9, label="targets")
    axes[1].set_ylabel("normal force (N)")
    axes[1].legend(fontsize=8, loc="lower right")
    z0 = run.object_state[0, 6]
    axes[2].plot(t, 1e3 * (run.object_state[:, 6] - z0), label="object z - z(0)")
    axes[2].plot(t, 1e3 * run.desired_motion[:, 2], ls="--", label="desired lift")
    axes[2].set_ylabel("height (mm)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(fontsize=8, loc="upper left")
    return save(fig, out / "pipeline_overview.png")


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
    """Final error against torque TV for each law over its robust-term gains."""
    fig = Figure(figsize=(6.5, 4.5))
    ax = fig.subplots()
    for law, points in doc["laws"].items():
        tv = [p["torque_tv"] for p in points]
        err = [p["final_error_rad"] for p in points]
        style = _style("joint", law)
        ax.loglog(tv, err, marker="o", **style)
        for p in points[::3]:
            ax.annotate(f"{p['alpha']:.3g}", (p["torque_tv"], p["final_error_rad"]), fontsize=6,
                        textcoords="offset points", xytext=(3, 3))
    ax.axvline(doc["tv_budget"], color="k", ls=":", lw=0.9, label="chattering budget")
    ax.set_xlabel("torque total variation (N m/s)")
    ax.set_ylabel("final error (rad)")
    ax.set_title("Each law over its robust-term gain alpha (rad/s^2, labels)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return save(fig, out / "fig_gain_study.png")

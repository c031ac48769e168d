"""Grasp force control, AFIM vs IMC (the paper's Fig 8)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..diagrams import build_grasp_diagram
from ..grasp_setup import GraspSetup, make_grasp_setup
from ..hand_interface.base import Hand
from ..sampled_station import loop_adder, loop_label
from ..scenario import Scenario
from ..metrics import (contact_slip, drift_metrics, grasp_metrics, object_motion_in_hand,
                       torque_metrics)
from ..simulation import simulate
from ..station import effort_limits
from ..visualization import start_recording, write_replay
from .common import (
    RunStatus,
    copy_first_replay,
    raise_if_failed,
    replay_path,
    run_status,
    save_logs,
    write_metrics,
)


@dataclass
class GraspRun:
    """One approach -> grasp [-> manipulate] run; logs every plant step.
    Forces in N (W frame), positions in m, angles in rad, torques in N m."""
    controller: str                # the grasp law (registry, grasp space)
    setup: GraspSetup
    status: RunStatus
    dropped: bool                  # the run stopped because the object left its place
    t: np.ndarray
    normal_forces: np.ndarray      # (N, n), n fingers
    contact_forces: np.ndarray     # (N, n, 3), finger on object
    contact_normals: np.ndarray    # (N, n, 3), push directions
    tangential_forces: np.ndarray  # (N, n), |f_t|
    desired_position: np.ndarray   # (N, n), X_d
    regulated_position: np.ndarray  # (N, n), X_r
    hand_state: np.ndarray         # (N, 16)
    object_state: np.ndarray       # (N, 13)
    torque: np.ndarray             # (N, m), applied (disturbance included)
    phase: np.ndarray              # (N,)
    pedestal_state: np.ndarray     # (N, 2) [z m, z' m/s] of the pedestal (0 = raised)
    desired_motion: np.ndarray | None   # (N, 18), manipulate runs only
    effort_limits: np.ndarray      # (m,) N m, the actuators'
    metrics: dict                  # the grasp's metrics (force over the supported hold)
    # {port: (N, size)} the driver's measured outputs (Hand.measured_outputs)
    driver_state: dict = field(default_factory=dict)
    actuation: np.ndarray | None = None        # (N, m) N m, the command in its actuator space
    # s: the grip law's metrics window ends here (t_grasp to it: force_ss_error_n's hold).
    force_window_end: float = np.inf
    tip_centers: np.ndarray | None = None      # (N, n, 3) m, W: the tip spheres' centres


def object_drop_check(plan, drop_distance: float, t_held: float, tip_centers, hand):
    """A simulate() check: the object has left its place. Before ``t_held`` (s)
    its COM must stay within ``drop_distance`` of where it rests; after, within
    ``drop_distance`` of where the grasp holds it relative to the centroid of the
    tip-sphere centres (``tip_centers``: q -> n x 3, the hand's, of the plant's
    model instance ``hand``; this follows the hand as it moves the object)."""
    def centroid(q):
        return np.mean(tip_centers(q), axis=0)
    offset0 = np.asarray(plan.p_WO) - centroid(plan.q_touch)
    p_rest = np.asarray(plan.p_WO)

    def check(plant, context):
        p = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("object")).translation()
        if context.get_time() < t_held:
            d = np.linalg.norm(p - p_rest)
            where = "from where it rested"
        else:
            d = np.linalg.norm(p - centroid(plant.GetPositions(context, hand)) - offset0)
            where = "out of the grasp"
        return f"object dropped ({1e3 * d:.1f} mm {where})" if d > drop_distance else ""
    return check


def simulate_grasp(scenario: Scenario | Config, mode: str, meshcat=None, replay_path=None,
                   manipulation: str | None = None, setup: GraspSetup | None = None
                   ) -> GraspRun:
    """Approach, then force control with grasp law ``mode`` [then the manipulate
    phase with object-space ``manipulation``], in cfg.loop's control loop;
    logs + grasp metrics. With a Meshcat the run is shown live, recorded, and
    written to ``replay_path``."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    setup = setup or make_grasp_setup(sc)
    gd = build_grasp_diagram(sc, setup, mode, meshcat, manipulation,
                             add_station=loop_adder(sc))
    start_recording(meshcat)
    label = f"grasp {mode}" if manipulation is None else f"manipulate {manipulation}"
    label += loop_label(cfg)
    res = simulate(gd.diagram, gd.t_end, gd.station, config=cfg.simulator, label=label,
                   checks=[drop_check(cfg, gd)])
    if replay_path is not None:
        write_replay(meshcat, replay_path)
    return grasp_run(cfg, gd, mode, res)


def drop_check(cfg: Config, gd):
    """Grasp diagram ``gd``'s object_drop_check, from half a second into the grasp on."""
    setup, station = gd.setup, gd.station
    return object_drop_check(setup.plan, cfg.grasp.drop_distance, setup.t_grasp + 0.5,
                             station.model.tip_centers, station.hand)


def grasp_run(cfg: Config, gd, mode: str, res) -> GraspRun:
    """The GraspRun of simulation ``res`` of grasp diagram ``gd`` (its loggers'
    data in ``res``'s context): logs and grasp metrics."""
    setup, manipulation = gd.setup, gd.manipulation
    logs = {name: lg.FindLog(res.context) for name, lg in gd.loggers.items()}
    t = logs["normal_forces"].sample_times()
    # A SharedPrefix branch logs the sample at its fork twice (equal).
    keep = np.r_[True, np.diff(t) > 0]
    data = {name: log.data().T[keep] for name, log in logs.items()}
    t = t[keep]
    data["tip_centers"] = tip_centers(gd.station.model, data["state"])
    fn = data["normal_forces"]
    k = data["normal_forces"].shape[1]
    f, n = data["contact_forces"].reshape(-1, k, 3), data["contact_normals"].reshape(-1, k, 3)
    ft = np.linalg.norm(f - fn[:, :, None] * n, axis=2)
    dropped = (not res.ok) and "object dropped" in res.message
    limits = effort_limits(gd.station.plant, gd.station.hand)
    metrics = _grasp_run_metrics(cfg, setup, t, (fn, ft), data, limits,
                                 manipulation is not None,
                                 dropped and res.t_end < (setup.t_manip if manipulation
                                                          else np.inf))
    return GraspRun(mode, setup, RunStatus.of(res), dropped, t, fn, f, n, ft,
                    data["desired_position"], data["regulated_position"], data["state"],
                    data["object_state"], data["torque"], data["phase"].ravel(),
                    data["pedestal_state"], data.get("desired_motion"), limits, metrics,
                    {n: data[n] for n in gd.station.measured() if n in data},
                    data.get("actuation"),
                    grip_window_end(cfg, setup, manipulation is not None),
                    data["tip_centers"])


def tip_centers(hand: Hand, hand_state) -> np.ndarray:
    """(N, fingers, 3) ``hand``'s tip-sphere centres p_WT (m, W) along the
    logged hand state [q; v]."""
    n = np.asarray(hand_state).shape[1] // 2
    return np.array([hand.tip_centers(q) for q in np.asarray(hand_state)[:, :n]])


def grip_window_end(cfg: Config, setup: GraspSetup, manipulation: bool) -> float:
    """When the grip law's own window ends (s): the object controller's
    takeover, or the support's withdrawal without one."""
    if cfg.grasp.hold_controller != "none" or manipulation:
        return setup.takeover(manipulation)
    return setup.withdraw_start(manipulation)


def _grasp_run_metrics(cfg, setup, t, forces, data, limits, manipulation: bool,
                       dropped: bool) -> dict:
    """Force metrics over the grip law's hold (t_grasp until the object
    controller takes over, or the withdrawal without one), the object's drift
    before and after the withdrawal (until t_manip in a manipulate run), and
    what the actuators applied (before t_manip)."""
    t_withdraw = setup.withdraw_start(manipulation)
    t_own = grip_window_end(cfg, setup, manipulation)
    hold = t < t_own
    fn, ft = forces                     # normal (N, 3) and |tangential| (N, 3), N
    metrics = grasp_metrics(t[hold], fn[hold], ft[hold], cfg.object.friction,
                            setup.force_targets, setup.t_grasp, dropped)
    keep = t <= (setup.t_manip if manipulation else np.inf)
    # The hold: the second half of the force control on the support (the first
    # holds the rise and the object's settling after it).
    t_hold = setup.t_grasp + 0.5 * (t_own - setup.t_grasp)
    metrics.update(drift_metrics(t[keep], data["object_state"][keep, 4:7], t_hold, t_withdraw))
    # The object in the hand from the hold on (through the withdrawal): only a grip
    # moves it there, as the manipulate phase's commanded motion starts at t_manip.
    t_end = setup.t_manip if manipulation else np.inf
    metrics.update(object_motion_in_hand(t, data["object_state"], t_hold, t_end))
    metrics.update(contact_slip(t, data["object_state"], data["tip_centers"],
                                data["contact_normals"], fn, t_hold, t_end))
    metrics.update(torque_metrics(data["torque"][keep], limits))
    return metrics


GRASP_SAVED = ("t", "normal_forces", "contact_forces", "contact_normals", "desired_position",
               "regulated_position", "hand_state", "object_state", "torque", "phase",
               "pedestal_state")


def run_grasp(scenario: Scenario | Config, out: Path | str | None = None, meshcat=None,
              runs: dict | None = None) -> dict:
    """Runs each of ``cfg.grasp.controllers`` and writes metrics.json,
    fig8_normal_forces_afim_vs_imc.png and log.npz into ``out`` (``runs``,
    {name: GraspRun} simulated elsewhere, are written instead of simulating).
    Raises ExperimentFailed (after writing) if a run stopped early."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    setup = make_grasp_setup(sc)
    names = cfg.grasp.controllers
    runs = runs or {name: simulate_grasp(sc, name, meshcat, replay_path(out, meshcat, name),
                                         setup=setup) for name in names}
    copy_first_replay(out, meshcat, names)
    if out is None:
        return runs
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    extra = {"status": run_status(runs),
             "contact_stiffness_n_per_m": {"true_at_target": setup.stiffness_true,
                                           "controller_estimate": setup.stiffness_estimate},
             "object_position_m": setup.plan.p_WO.tolist(), "setup": setup_summary(setup)}
    write_metrics(out, "grasp", cfg, {k: r.metrics for k, r in runs.items()}, extra)
    save_logs(out, runs, GRASP_SAVED, t_grasp=setup.t_grasp)
    plots.fig8(runs, setup, out, [f.name for f in sc.hand.fingers()])
    raise_if_failed(runs)
    return runs


def setup_summary(setup: GraspSetup) -> dict:
    """The values the config left open, as resolved for the run (metrics.json)."""
    return {"object_size_m": list(setup.object_size),
            "pedestal_height_m": setup.pedestal_height, "geometry": setup.plan.geometry,
            "force_targets_n": setup.force_targets.tolist(),
            "planned_friction_margin_n": setup.friction_margin,
            "t_grasp_s": setup.t_grasp, "t_withdraw_s": setup.t_withdraw,
            "t_manipulate_s": setup.t_manip}

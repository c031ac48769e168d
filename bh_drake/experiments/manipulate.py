"""Object manipulation with object-space HOSM vs CTC (the paper's Figs 6-7)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import plots
from ..config import Config
from ..diagrams import build_grasp_diagram
from ..grasp_setup import GraspSetup, make_grasp_setup
from ..metrics import (contact_slip, manipulation_metrics, object_tracking_errors,
                       torque_metrics)
from ..sampled_station import loop_adder, loop_label
from ..scenario import Scenario
from ..simulation import SharedPrefix
from .common import (
    copy_first_replay,
    raise_if_failed,
    replay_path,
    run_status,
    safe_name,
    save_logs,
    write_metrics,
)
from .grasp import GraspRun, drop_check, grasp_run, setup_summary, simulate_grasp


@dataclass
class ManipulationRun:
    """Approach -> grasp (AFIM) -> manipulate; ``grasp`` holds the whole run's
    logs and the grasp phase's metrics, the rest is the manipulate window."""
    controller: str            # the object-space law
    grasp: GraspRun
    t: np.ndarray              # s, from t_manip on
    e_p: np.ndarray            # (N, 3) m, position error (W)
    e_R: np.ndarray            # (N, 3) rad, rotation vector of R R_d^T (W)
    metrics: dict              # manipulation metrics

    @property
    def status(self):
        return self.grasp.status


def simulate_manipulation(scenario: Scenario | Config, controller: str, meshcat=None,
                          replay_path=None, setup: GraspSetup | None = None
                          ) -> ManipulationRun:
    """Approach -> grasp (AFIM) -> manipulate with object-space ``controller``."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    run = simulate_grasp(sc, "afim", meshcat, replay_path, manipulation=controller,
                         setup=setup)
    return _manipulation_run(cfg, controller, run)


def simulate_manipulations(scenario: Scenario | Config, controllers,
                           setup: GraspSetup | None = None) -> dict:
    """{controller: ManipulationRun} of each object-space law in ``controllers``,
    equal to simulate_manipulation's runs to the bit, with the part before the
    hand-over simulated once: until phase 2 the torque switch does not read the
    object law, so every law's run is the same up to there. One diagram holds
    all the laws behind a switch (build_grasp_diagram); the run forks a step
    before phase 2 (simulation.SharedPrefix), in cfg.loop's control loop as
    simulate_manipulation's. A single law runs on its own."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    controllers = list(dict.fromkeys(controllers))
    setup = setup or make_grasp_setup(sc)
    if len(controllers) < 2:
        return {c: simulate_manipulation(sc, c, setup=setup) for c in controllers}
    gd = build_grasp_diagram(sc, setup, "afim", manipulation=tuple(controllers),
                             add_station=loop_adder(sc))
    dt = cfg.plant.time_step
    t_fork = dt * (math.floor(setup.takeover(True) / dt + 1e-6) - 1)
    select = {c: (lambda context, c=c: gd.select_law(context, c)) for c in controllers}
    prefix = SharedPrefix(gd.diagram, t_fork, gd.station, select[controllers[0]],
                          [drop_check(cfg, gd)], config=cfg.simulator,
                          label=f"manipulate{loop_label(cfg)}")
    runs = {c: _manipulation_run(cfg, c, grasp_run(cfg, gd, "afim", prefix.branch(
        gd.t_end, select[c], label=f"manipulate {c}"))) for c in controllers}
    first = runs[controllers[0]].grasp
    if np.any(first.phase[first.t <= t_fork + 1e-9] >= 2):
        raise RuntimeError(f"phase 2 began before the fork at t={t_fork:.4f} s")
    return runs


def _manipulation_run(cfg: Config, controller: str, run: GraspRun) -> ManipulationRun:
    t_manip = run.setup.t_manip
    # Errors against X_do relative to the pose the controller latched when it took
    # over (before the support's withdrawal); the metrics' window is the motion and hold.
    t_all, e_p, e_R = object_tracking_errors(run.t, run.object_state, run.desired_motion,
                                             run.setup.takeover(True))
    window = t_all >= t_manip - 1e-9
    t_m, e_p, e_R = t_all[window], e_p[window], e_R[window]
    k = run.t >= t_manip - 1e-9
    metrics = manipulation_metrics(
        t_m, e_p, e_R, run.normal_forces[k], run.tangential_forces[k],
        cfg.object.friction, run.setup.force_targets, run.dropped)
    metrics.update(torque_metrics(run.torque[k], run.effort_limits))
    metrics.update(contact_slip(run.t, run.object_state, run.tip_centers,
                                run.contact_normals.reshape(len(run.t), -1),
                                run.normal_forces, t_manip))
    return ManipulationRun(controller, run, t_m, e_p, e_R, metrics)


MANIPULATION_SAVED = ("normal_forces", "contact_forces", "hand_state", "object_state",
                      "torque", "phase", "desired_motion")


def run_manipulate(scenario: Scenario | Config, out: Path | str | None = None, meshcat=None,
                   runs: dict | None = None) -> dict:
    """Each of ``cfg.manipulation.controllers``; writes metrics.json,
    fig6_object_position_error.png, fig7_object_orientation_error.png, log.npz
    (``runs``, {name: ManipulationRun} simulated elsewhere, are written instead)."""
    sc = Scenario.of(scenario)
    cfg = sc.cfg
    setup = make_grasp_setup(sc)
    sc.hand.check_experiment(cfg, "manipulate", setup)
    names = cfg.manipulation.controllers
    if not runs:
        runs = simulate_manipulations(sc, names, setup) if meshcat is None else {
            n: simulate_manipulation(sc, n, meshcat, replay_path(out, meshcat, n), setup)
            for n in names}
    copy_first_replay(out, meshcat, names)
    if out is None:
        return runs
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    extra = {"status": run_status(runs),
             "grasp_phase": {k: r.grasp.metrics for k, r in runs.items()},
             "t_manipulate_s": setup.t_manip, "setup": setup_summary(setup)}
    write_metrics(out, "manipulate", cfg, {k: r.metrics for k, r in runs.items()}, extra)
    logs = {k: r.grasp for k, r in runs.items()}
    errors = {k: {"manip_t": r.t, "e_p": r.e_p, "e_R": r.e_R} for k, r in runs.items()}
    save_logs(out, logs, ("t",) + MANIPULATION_SAVED, t_manip=setup.t_manip,
              **{f"{safe_name(k)}_{key}": v for k, e in errors.items() for key, v in e.items()})
    plots.fig6(runs, out)
    plots.fig7(runs, out)
    raise_if_failed(runs)
    return runs

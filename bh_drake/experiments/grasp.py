"""Grasp force control, AFIM vs IMC (the paper's Fig 8)."""
from pathlib import Path

import numpy as np

from .. import plots
from .. import kinematics as kin
from ..config import Config
from ..diagrams import build_grasp_diagram
from ..metrics import grasp_metrics
from ..simulation import simulate
from ..visualization import start_recording, write_replay
from .common import _copy_first_replay, _replay, raise_if_failed, run_status, write_metrics


def object_drop_check(plan, drop_distance: float, t_held: float):
    """A simulate() check: the object has left its place. Before ``t_held`` (s)
    its COM must stay within ``drop_distance`` of where it rests; after, within
    ``drop_distance`` of where the grasp holds it relative to the centroid of the
    three tip-sphere centres (this follows the hand as it moves the object)."""
    def centroid(q):
        return np.mean([kin.fingertip_position(q, f, kin.L_TIP_CENTER)
                        for f in kin.FINGERS], axis=0)
    offset0 = np.asarray(plan.p_WO) - centroid(plan.q_touch)

    p_rest = np.asarray(plan.p_WO)

    def check(plant, context):
        p = plant.EvalBodyPoseInWorld(context, plant.GetBodyByName("object")).translation()
        if context.get_time() < t_held:
            d = np.linalg.norm(p - p_rest)
            where = "from where it rested"
        else:
            hand = plant.GetModelInstanceByName("barrett_hand")
            d = np.linalg.norm(p - centroid(plant.GetPositions(context, hand)) - offset0)
            where = "out of the grasp"
        return f"object dropped ({1e3 * d:.1f} mm {where})" if d > drop_distance else ""
    return check


def simulate_grasp(cfg: Config, mode: str, meshcat=None, replay_path=None,
                   manipulation: str | None = None) -> dict:
    """Approach, then force control with ``mode`` ('afim' or 'imc') [then the
    manipulate phase with object-space ``manipulation`` ('hosm' or 'ctc')];
    logs + grasp metrics. With a Meshcat the run is shown live, recorded, and
    written to ``replay_path``."""
    gd = build_grasp_diagram(cfg, mode, meshcat, manipulation)
    start_recording(meshcat)
    res = simulate(gd.diagram, gd.t_end, gd.handles.plant,
                   checks=[object_drop_check(gd.plan, cfg.grasp.drop_distance,
                                             gd.t_grasp + 0.5)])
    if replay_path is not None:
        write_replay(meshcat, replay_path)
    ctx = res.context
    logs = {name: lg.FindLog(ctx) for name, lg in gd.loggers.items()}
    t = logs["normal_forces"].sample_times().copy()
    fn = logs["normal_forces"].data().T.copy()
    f = logs["contact_forces"].data().T.reshape(-1, 3, 3)
    n = logs["contact_normals"].data().T.reshape(-1, 3, 3)
    ft = f - fn[:, :, None] * n
    run = {"t": t, "normal_forces": fn, "contact_forces": f, "contact_normals": n,
           "tangential_forces": np.linalg.norm(ft, axis=2),
           "desired_position": logs["desired_position"].data().T.copy(),
           "regulated_position": logs["regulated_position"].data().T.copy(),
           "hand_state": logs["state"].data().T.copy(),
           "object_state": logs["object_state"].data().T.copy(),
           "torque": logs["torque"].data().T.copy(),
           "phase": logs["phase"].data().ravel().copy(),
           "ok": res.ok, "message": res.message, "t_end": res.t_end,
           "wall_time": res.wall_time, "t_grasp": gd.t_grasp, "t_manip": gd.t_manip,
           "stiffness_true": gd.stiffness_true, "stiffness_estimate": gd.stiffness_estimate,
           "plan": gd.plan}
    if "desired_motion" in logs:
        run["desired_motion"] = logs["desired_motion"].data().T.copy()
    run["dropped"] = (not res.ok) and "object dropped" in res.message
    t_stop = gd.t_manip if manipulation else np.inf
    hold = t < t_stop
    run["metrics"] = grasp_metrics(t[hold], fn[hold], run["tangential_forces"][hold],
                                   cfg.object.friction, cfg.grasp.desired_force, gd.t_grasp,
                                   run["dropped"] and res.t_end < t_stop)
    return run


def run_grasp(cfg: Config, out: Path | str | None = None, meshcat=None) -> dict:
    """Runs each of ``cfg.grasp.controllers`` and writes metrics.json,
    fig8_normal_forces_afim_vs_imc.png and log.npz into ``out``.
    Raises ExperimentFailed (after writing) if a run stopped early."""
    runs = {name: simulate_grasp(cfg, name, meshcat, _replay(out, meshcat, name))
            for name in cfg.grasp.controllers}
    _copy_first_replay(out, meshcat, cfg.grasp.controllers)
    if out is None:
        return runs
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    any_run = next(iter(runs.values()))
    extra = {"status": run_status(runs),
             "contact_stiffness_n_per_m": {"true_at_desired_force": any_run["stiffness_true"],
                                           "controller_estimate":
                                               any_run["stiffness_estimate"]},
             "object_position_m": any_run["plan"].p_WO.tolist()}
    write_metrics(out, "grasp", cfg, {k: r["metrics"] for k, r in runs.items()}, extra)
    keys = ("t", "normal_forces", "contact_forces", "contact_normals", "desired_position",
            "regulated_position", "hand_state", "object_state", "torque", "phase")
    np.savez_compressed(out / "log.npz", t_grasp=any_run["t_grasp"],
                        **{f"{k}_{key}": r[key] for k, r in runs.items() for key in keys})
    plots.fig8(runs, cfg.grasp.desired_force, out)
    raise_if_failed(runs)
    return runs

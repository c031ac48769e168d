"""Real-time factors of the experiments, written as JSON (``bh-drake bench``).

Speed is measured here, never asserted in tests.
"""
import json
import os
import platform
from pathlib import Path

from .config import Config, to_dict
from .diagrams import build_joint_tracking_diagram
from .simulation import simulate


def _best_wall(cfg, repeats, controller, replay=None):
    walls, last = [], None
    for _ in range(repeats):
        jd = build_joint_tracking_diagram(cfg, controller, replay)
        res = simulate(jd.diagram, cfg.duration, jd.handles.plant)
        walls.append(res.wall_time)
        last = (jd, res)
    return min(walls), last


def bench_joints(cfg: Config, repeats: int = 3) -> dict:
    """Real-time factor (simulated s per wall s) of the joint experiment.

    Per controller: the closed loop, and its floor, the same plant replaying the
    controller's logged torques from a C++ TrajectorySource (same motion, same
    joint-limit contacts, no Python). ``ratio_to_floor`` = closed-loop wall time
    over the replay's: what the controller adds. ``zero_torque`` is listed too;
    it is not a fair floor (the fingers then rest on their joint limits, and
    the plant's step costs differ). Best of ``repeats`` runs.
    """
    rows = {}
    wall, _ = _best_wall(cfg, repeats, None)
    rows["zero_torque"] = {"wall_time_s": wall, "real_time_factor": cfg.duration / wall}
    for name in cfg.joints.controllers:
        wall, (jd, res) = _best_wall(cfg, repeats, name)
        log = jd.loggers["torque"].FindLog(res.context)
        replay = (log.sample_times(), log.data().T)
        floor, _ = _best_wall(cfg, repeats, None, replay)
        rows[name] = {"wall_time_s": wall, "real_time_factor": cfg.duration / wall,
                      "replay_wall_time_s": floor,
                      "replay_real_time_factor": cfg.duration / floor,
                      "ratio_to_floor": wall / floor,
                      "controller_us_per_step": 1e6 * (wall - floor) * cfg.plant.time_step
                      / cfg.duration}
    return {"sim_time_s": cfg.duration, "rows": rows}


def run_bench(cfg: Config, out: Path) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {"machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                       "platform": platform.platform()},
           "config": to_dict(cfg), "joints": bench_joints(cfg)}
    (out / "bench.json").write_text(json.dumps(doc, indent=2) + "\n")
    print(f"joints ({cfg.duration} s simulated, best of 3)")
    print(f"{'controller':<12} {'RTF':>8} {'replay RTF':>11} {'x floor':>8} {'us/step':>8}")
    for name, row in doc["joints"]["rows"].items():
        print(f"{name:<12} {row['real_time_factor']:>8.2f} "
              f"{row.get('replay_real_time_factor', float('nan')):>11.2f} "
              f"{row.get('ratio_to_floor', float('nan')):>8.2f} "
              f"{row.get('controller_us_per_step', float('nan')):>8.1f}")
    return doc

"""Real-time factors of the experiments, written as JSON (``bh-drake bench``).

Speed is measured here, never asserted in tests.
"""
import copy
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.geometry import HydroelasticContactRepresentation
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from .config import Config, to_dict
from .diagrams import AddPedestalWithdrawal, build_grasp_diagram, build_joint_tracking_diagram
from .experiments.grasp import simulate_grasp
from .experiments.manipulate import simulate_manipulation
from .experiments.table import run_plain
from .load import load_config
from .simulation import _Run, set_quiet, simulate
from .station import AddHandStation, ObjectPlacement
from .sweep.bench import bench_sweep
from .sweep.task import versions


def _best_wall(cfg, repeats, controller, replay=None):
    walls, last = [], None
    for _ in range(repeats):
        jd = build_joint_tracking_diagram(cfg, controller, replay)
        res = simulate(jd.diagram, cfg.duration, jd.station, config=cfg.simulator)
        walls.append(res.wall_time)
        last = (jd, res)
    return min(walls), last


def _paired_joints(cfg, controller: str, replay, repeats: int) -> dict:
    """The joint experiment's closed loop and its torque replay advanced together
    (advance_paired), the least CPU time of ``repeats`` pairings of each."""
    closed, floor = [], []
    for _ in range(repeats):
        runs = {}
        for key, ctrl, rep in (("closed", controller, None), ("floor", None, replay)):
            jd = build_joint_tracking_diagram(cfg, ctrl, rep)
            runs[key] = _Run(jd.diagram, jd.station, [], 10, cfg.simulator)
        cpu = advance_paired(runs, {"run": cfg.duration})
        closed.append(cpu["closed"]["run"])
        floor.append(cpu["floor"]["run"])
    c, f = min(closed), min(floor)
    return {"ratio_to_floor": c / f,
            "controller_us_per_step": 1e6 * (c - f) * cfg.plant.time_step / cfg.duration}


def bench_joints(cfg: Config, repeats: int = 3) -> dict:
    """Real-time factor (simulated s per wall s) of the joint experiment.

    Per controller: the closed loop, and its floor, the same plant replaying the
    controller's logged torques from a C++ TrajectorySource (same motion, same
    joint-limit contacts, no Python). ``ratio_to_floor`` = closed-loop wall time
    over the replay's: what the controller adds. ``zero_torque`` is listed too;
    it is not a fair floor (the fingers then rest on their joint limits, and
    the plant's step costs differ). Best of ``repeats`` runs; ``paired``: the
    same two advanced together in one process (CPU time), so a slow spell of
    the host falls on both.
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
                      / cfg.duration, "paired": _paired_joints(cfg, name, replay, repeats)}
    return {"sim_time_s": cfg.duration, "rows": rows}


def build_replay_diagram(cfg: Config, setup, t, tau, manipulation: bool = True):
    """The pipeline's station (hand, object, pedestal and its withdrawal, the
    disturbance) driven by the logged actuator torques from a C++
    TrajectorySource (zero-order hold): the same motion and contacts as the
    closed loop, with no Python system evaluated (the sensor is not read)."""
    builder = DiagramBuilder()
    placement = ObjectPlacement(setup.object_size, setup.plan.p_WO, setup.pedestal_height)
    station = AddHandStation(builder, cfg, placement)
    src = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(
        np.asarray(t), np.asarray(tau).T)))
    builder.Connect(src.get_output_port(), station.torque_input())
    AddPedestalWithdrawal(builder, cfg, setup, station, manipulation)
    return builder.Build(), station


def contact_query_cost(diagram, h, context, repeats: int = 200) -> dict:
    """Wall time of the geometry query the plant makes each step (hydroelastic
    contact surfaces with point fallback) at the state in ``context``, and the
    contact surfaces' polygon counts."""
    pc = h.plant.GetMyContextFromRoot(context)
    query = h.plant.get_geometry_query_input_port().Eval(pc)
    rep = HydroelasticContactRepresentation.kPolygon
    start = time.perf_counter()
    for _ in range(repeats):
        surfaces, _pairs = query.ComputeContactSurfacesWithFallback(rep)
    per_query = (time.perf_counter() - start) / repeats
    return {"query_s": per_query, "surfaces": len(surfaces),
            "polygons": [s.num_faces() for s in surfaces]}


def bench_pipeline(cfg: Config, repeats: int = 2) -> dict:
    """Time per simulated second of the approach -> grasp -> manipulate pipeline
    (HOSM + AFIM) against its floor, the same plant replaying the pipeline's
    logged actuation; and the contact query's share of a plant step."""
    walls, run = [], None
    for _ in range(repeats):
        run = simulate_manipulation(cfg, "hosm")
        walls.append(run.status.wall_time)
    g = run.grasp
    sim_time = float(g.t[-1])
    floor_walls = []
    for _ in range(repeats):
        diagram, h = build_replay_diagram(cfg, g.setup, g.t, g.torque)
        res = simulate(diagram, sim_time, h, config=cfg.simulator)
        floor_walls.append(res.wall_time)
    steps = sim_time / cfg.plant.time_step
    floor = min(floor_walls)
    query = contact_query_cost(diagram, h, res.context)
    pc = h.plant.GetMyContextFromRoot(res.context)
    replay_end = h.plant.GetPositions(pc, h.plant.GetModelInstanceByName("object"))[4:]
    return {"sim_time_s": sim_time,
            "pipeline_s_per_sim_s": min(walls) / sim_time,
            "floor_s_per_sim_s": floor / sim_time,
            "ratio_to_floor": min(walls) / floor,
            "python_us_per_step": 1e6 * (min(walls) - floor) / steps,
            "plant_step_us": 1e6 * floor / steps,
            "contact_query_us": 1e6 * query["query_s"],
            "contact_query_share_of_step": query["query_s"] / (floor / steps),
            "contact_surfaces_at_end": query["surfaces"],
            "contact_polygons_at_end": query["polygons"],
            "finger_resolution_hint_m": cfg.hand.finger_resolution_hint,
            "replay_object_position_error_m": float(np.linalg.norm(
                replay_end - g.object_state[-1, 4:7])),
            "manipulation_metrics": run.metrics, "grasp_phase_metrics": g.metrics,
            "phases": bench_phases(cfg, g)}


def phase_ends(setup, manipulation: bool = True) -> dict:
    """{phase: its end time (s)} of the pipeline, in order: approach, grasp,
    hold (the object law holds the object on its support) and manipulate."""
    return {"approach": setup.t_grasp, "grasp": setup.takeover(manipulation),
            "hold": setup.t_manip, "manipulate": setup.t_end(manipulation)}


def advance_paired(runs: dict, ends: dict, chunk: float = 0.02) -> dict:
    """Advances every _Run of ``runs`` ({name: run}) to each of ``ends``
    ({phase: end time}) in ``chunk`` s pieces, one run after the other (who goes
    first alternating): {name: {phase: CPU s}}. A slow spell of the host falls
    on all of them alike, which timing them one after the other cannot give."""
    cpu = {name: dict.fromkeys(ends, 0.0) for name in runs}
    order, t, piece = list(runs), 0.0, 0
    for phase, end in ends.items():
        while t < end - 1e-12:
            t, piece = min(round(t + chunk, 9), end), piece + 1
            for name in (order if piece % 2 else order[::-1]):
                start = time.process_time()
                result = runs[name].advance(t)
                cpu[name][phase] += time.process_time() - start
                if not result.ok:
                    raise RuntimeError(f"{name} stopped at t={t:g} s: {result.message}")
    return cpu


def bench_phases(cfg: Config, g) -> dict:
    """The pipeline (``g``: its grasp run) and its torque-replay floor advanced
    together (advance_paired): per phase and over the run, CPU us a step of
    each, the Python's share (their difference) and the ratio."""
    setup, dt = g.setup, cfg.plant.time_step
    gd = build_grasp_diagram(cfg, setup, "afim", None, "hosm")
    diagram, h = build_replay_diagram(cfg, setup, g.t, g.torque)
    ends = phase_ends(setup)
    cpu = advance_paired({"closed": _Run(gd.diagram, gd.station, [], 10, cfg.simulator),
                          "floor": _Run(diagram, h, [], 10, cfg.simulator)}, ends)
    rows, start = {}, 0.0
    for phase, end in {**ends, "whole": ends["manipulate"]}.items():
        phases = list(ends) if phase == "whole" else [phase]
        steps = round((end - (0.0 if phase == "whole" else start)) / dt)
        closed, floor = (sum(cpu[k][p] for p in phases) for k in ("closed", "floor"))
        rows[phase] = {"us_per_step": 1e6 * closed / steps,
                       "floor_us_per_step": 1e6 * floor / steps,
                       "python_us_per_step": 1e6 * (closed - floor) / steps,
                       "ratio_to_floor": closed / floor}
        start = end
    return rows


def bench_resolution(cfg: Config, hints=(0.003, 0.005, 0.008)) -> dict:
    """Grasp (AFIM) wall time and force error against the fingers' mesh resolution."""
    rows = {}
    for hint in hints:
        c = copy.deepcopy(cfg)
        c.hand.finger_resolution_hint = hint
        c.grasp.controllers = ["afim"]
        run = simulate_grasp(c, "afim")
        rows[f"{hint * 1e3:g}mm"] = {
            "s_per_sim_s": run.status.wall_time / float(run.t[-1]),
            "force_ss_error_n": run.metrics["force_ss_error_n"],
            "force_ripple_std_n": float(run.normal_forces[-500:].std(axis=0).max())}
    return rows


def bench_fast(cfg: Config, out: Path) -> dict:
    """Grasp (AFIM, the sweep's 2 s hold) wall time at ``cfg`` and on the fast
    preset (point contact) over it; ``success_agreement`` is read from
    OUT/fast_agreement.json (benchmarks/bench_fast_agreement.py) if present."""
    rows = {}
    fast = load_config("fast", base=cfg)
    # The fast preset at 2 ms too (the issue's question; the preset keeps 1 ms:
    # the contact time-constant check refuses stiff objects at 2 ms).
    for name, c in (("default", cfg), ("fast", fast),
                    ("fast_2ms", load_config(None, ["plant.time_step=0.002"], base=fast))):
        c = load_config(None, ["grasp.hold_time=2.0"], base=c)
        run = simulate_grasp(c, "afim")
        rows[name] = {"wall_s": run.status.wall_time,
                      "force_ss_error_n": run.metrics["force_ss_error_n"],
                      "object_dropped": run.metrics["object_dropped"]}
    doc = {"grasp": rows, "speedup": rows["default"]["wall_s"] / rows["fast"]["wall_s"],
           "speedup_2ms": rows["default"]["wall_s"] / rows["fast_2ms"]["wall_s"],
           "success_agreement": None}
    agreement = Path(out) / "fast_agreement.json"
    if agreement.is_file():
        measured = json.loads(agreement.read_text())
        # Not measured by this bench: the file's name, its date and its criterion go
        # with the figure, so a reader can tell a leftover from this run's.
        doc["success_agreement_from"] = {
            "file": str(agreement), "criteria": measured.get("success_criteria"),
            "modified_utc": time.strftime("%Y-%m-%dT%H:%MZ",
                                          time.gmtime(agreement.stat().st_mtime))}
        doc["success_agreement"] = measured["success_agreement"]
        doc["success_agreement_by_controller"] = {
            c: row["success_agreement"] for c, row in measured["controllers"].items()}
    return doc


def bench_overhead(cfg: Config, repeats: int = 3) -> dict:
    """A sweep task's wall time outside the simulation (config, checks, planning,
    diagram build), as a share of the task: joints and grasp, after a first
    task that pays the imports."""
    set_quiet(True)
    doc = {}
    for experiment, controller in (("joints", "hosm"), ("grasp", "afim")):
        plain = to_dict(cfg)
        shares = []
        for _ in range(repeats + 1):
            start = time.perf_counter()
            run = run_plain(experiment, plain, [controller])[controller]
            shares.append(1.0 - run.status.wall_time / (time.perf_counter() - start))
        doc[experiment] = {"first_task": shares[0], "overhead_share": max(shares[1:])}
    set_quiet(False)
    doc["overhead_share"] = max(doc[e]["overhead_share"] for e in ("joints", "grasp"))
    return doc


def bench_sweep_rates() -> dict:
    """The sweep bench's samples per minute on 1 and 2 local workers."""
    res = bench_sweep(None, workers=(1, 2), serial=False)
    return {"samples_per_minute": {w: res["results"][f"workers_{w}"]["samples_per_min"]
                                   for w in (1, 2)},
            "parallel_capacity": res["machine"]["parallel_capacity"]}


def machine_speed(repeats: int = 3) -> dict:
    """How fast this machine runs plain Python and small numpy calls right now
    (best of ``repeats``), and its load: a machine of the same kind has been
    measured twice as slow on one day as on another, so times from different
    days compare only through these."""
    loop, small = float("inf"), float("inf")
    a = np.ones(3)
    for _ in range(repeats):
        start = time.perf_counter()
        total = 0
        for i in range(1_000_000):
            total += i * i
        loop = min(loop, time.perf_counter() - start)
        start = time.perf_counter()
        for _ in range(10_000):
            a @ a
        small = min(small, (time.perf_counter() - start) / 10_000)
    return {"python_loop_1e6_s": loop, "numpy_small_call_us": 1e6 * small,
            "load_average_1min": os.getloadavg()[0]}


def bench_compile() -> dict:
    """What the compiled kernels cost before they are fast: a fresh process
    importing bh_drake (``import_s``) and calling each kernel once
    (bh_drake.hand_interface.table.warm_up) with NUMBA_CACHE_DIR an empty directory
    (``cold_s``: numba's compile, once per install) and then with that cache
    (``warm_s``: what every later process pays, a sweep worker's first task
    among them)."""
    code = ("import time; t = time.perf_counter(); import bh_drake.compiled; "
            "i = time.perf_counter() - t; from bh_drake.hand_interface.table import warm_up; "
            "print(i, warm_up())")
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        runs = [subprocess.run([sys.executable, "-c", code], env=env, check=True,
                               capture_output=True, text=True).stdout.split() for _ in range(2)]
    return {"cold_s": float(runs[0][1]), "warm_s": float(runs[1][1]),
            "import_s": float(runs[1][0])}


def measured() -> dict:
    """When (UTC) and on which code a bench runs: docs/performance.md names each
    table by both."""
    return {"utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), **versions()}


def run_bench(cfg: Config, out: Path) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    doc = {"measured": measured(),
           "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                       "platform": platform.platform(), **machine_speed()},
           "config": to_dict(cfg), "joints": bench_joints(cfg),
           "pipeline": bench_pipeline(cfg), "finger_mesh_resolution": bench_resolution(cfg),
           "fast": bench_fast(cfg, out), "compile": bench_compile()}
    doc["sweep"] = {**bench_sweep_rates(), **bench_overhead(cfg)}
    (out / "bench.json").write_text(json.dumps(doc, indent=2) + "\n")
    m = doc["machine"]
    print(f"machine: {m['cpus']} cores, a 1e6-iteration Python loop "
          f"{m['python_loop_1e6_s']:.3f} s, a small numpy call {m['numpy_small_call_us']:.2f} us, "
          f"load {m['load_average_1min']:.2f}")
    print(f"joints ({cfg.duration} s simulated, best of 3)")
    print(f"{'controller':<12} {'RTF':>8} {'replay RTF':>11} {'x floor':>8} {'us/step':>8}")
    for name, row in doc["joints"]["rows"].items():
        print(f"{name:<12} {row['real_time_factor']:>8.2f} "
              f"{row.get('replay_real_time_factor', float('nan')):>11.2f} "
              f"{row.get('ratio_to_floor', float('nan')):>8.2f} "
              f"{row.get('controller_us_per_step', float('nan')):>8.1f}")
    p = doc["pipeline"]
    print(f"pipeline ({p['sim_time_s']:.1f} s simulated): {p['pipeline_s_per_sim_s']:.2f} s/s, "
          f"floor (torque replay) {p['floor_s_per_sim_s']:.2f} s/s, ratio "
          f"{p['ratio_to_floor']:.2f}; plant step {p['plant_step_us']:.0f} us, contact query "
          f"{p['contact_query_us']:.0f} us ({100 * p['contact_query_share_of_step']:.0f}% of a "
          f"step, polygons {p['contact_polygons_at_end']})")
    for hint, row in doc["finger_mesh_resolution"].items():
        print(f"finger mesh {hint}: {row['s_per_sim_s']:.2f} s/s, AFIM ss error "
              f"{row['force_ss_error_n']:.4f} N, ripple std {row['force_ripple_std_n']:.3f} N")
    c = doc["compile"]
    print(f"compiled kernels: {c['cold_s']:.1f} s on a first call with an empty cache, "
          f"{c['warm_s']:.2f} s from the cache; importing bh_drake {c['import_s']:.2f} s")
    print(format_speed(doc))
    return doc


def format_speed(doc: dict) -> str:
    f, sw = doc["fast"], doc["sweep"]
    agreement = f["success_agreement"]
    rates = ", ".join(f"{w} worker(s) {r:.1f}" for w, r in sw["samples_per_minute"].items())
    return "\n".join([
        f"fast preset: grasp {f['grasp']['default']['wall_s']:.1f} s -> "
        f"{f['grasp']['fast']['wall_s']:.1f} s (x{f['speedup']:.2f}); success agreement "
        + (f"{100 * agreement:.1f}%" if agreement is not None else
           "not measured (benchmarks/bench_fast_agreement.py)"),
        *([f"fast preset at a 2 ms step: {f['grasp']['fast_2ms']['wall_s']:.1f} s "
           f"(x{f['speedup_2ms']:.2f}), force error "
           f"{f['grasp']['fast_2ms']['force_ss_error_n']:.3f} N (1 ms: "
           f"{f['grasp']['fast']['force_ss_error_n']:.3f} N)"] if "speedup_2ms" in f else []),
        f"sweep: samples/min {rates}; per-task overhead {100 * sw['overhead_share']:.1f}% "
        f"(joints {100 * sw['joints']['overhead_share']:.1f}%, grasp "
        f"{100 * sw['grasp']['overhead_share']:.1f}%)"])

"""docs/hardware.md's generated blocks, from the measured JSON in docs/hardware/:
the period x delay map (``bh-drake loop-study``'s loop_study.json) and the two
processes' figures and sockets (benchmarks/lcm_loop.py's lcm_loop.json) and the
driver's step (benchmarks/bench_driver.py's driver_step.json) and the lockstep
run against cfg.loop (benchmarks/lockstep_vs_loop.py's lockstep_vs_loop.json),
and each hand's own blocks (its HandLcm.doc_blocks)."""
from __future__ import annotations

import json
from pathlib import Path

import yaml

from ..docs_tuning import gains_text, rate, study_entry
from ..hand_interface.table import unchecked_hands
from ..report import format_value as v

HARDWARE = Path("docs/hardware")
STUDY = HARDWARE / "loop_study.json"
LOOP = HARDWARE / "lcm_loop.json"
DRIVER_STEP = HARDWARE / "driver_step.json"
LOOP_TUNE = HARDWARE / "loop_tune.json"
LOCKSTEP = HARDWARE / "lockstep_vs_loop.json"


def _cell(row: dict) -> str:
    if row["experiment"] == "grasp":
        what = "dropped" if row.get("object_dropped") else f"{v(100 * row['force_ss_error_rel'])}%"
    else:
        what = f"{v(row['final_error_rad'])} rad" if row.get("final_error_rad") is not None \
            else "failed"
    return f"{'holds' if row['holds'] else '**fails**'} ({what})"


def _breaks(rows: dict) -> str:
    """Where the claim fails, in words: the failing (period/delay ms) cells."""
    broken = sorted(k for k, r in rows.items() if not r["holds"])
    if not broken:
        return "Holds over the whole grid."
    cells = ", ".join(f"{v(p)}/{v(d)}" for p, d in broken)
    base = min(rows)
    note = " It misses the tolerance at the fastest undelayed loop too: the baseline " \
        "itself." if base in broken else ""
    return f"Fails in {len(broken)} of {len(rows)} cells (period/delay, ms): {cells}.{note}"


def study_block(doc: dict) -> str:
    """One table per (config, experiment, controller): rows the periods,
    columns the delays; each cell whether the claim holds and its error."""
    out = []
    keys = sorted({(r["config"], r["experiment"], r["controller"]) for r in doc["rows"]},
                  key=lambda k: (k[0] != doc["configs"][0], k[1], k[2]))
    delays = doc["delays_ms"]
    for config, experiment, controller in keys:
        rows = {(r["period_ms"], r["delay_ms"]): r for r in doc["rows"]
                if (r["config"], r["experiment"], r["controller"]) == (config, experiment,
                                                                        controller)}
        out += [f"**{experiment} {controller}** (`--config {config}`)", "",
                "| period \\ delay | " + " | ".join(f"{v(d)} ms" for d in delays) + " |",
                "|---|" + "---|" * len(delays)]
        for p in doc["periods_ms"]:
            out.append(f"| {v(p)} ms | " + " | ".join(
                _cell(rows[(p, d)]) if (p, d) in rows else "" for d in delays) + " |")
        out += ["", _breaks(rows), ""]
    return "\n".join(out).rstrip()


def _run_rows(doc: dict) -> list[str]:
    g, j, k = doc["grasp"], doc["joints"], doc["kill"]
    gc, jc = g["controller"], j["controller"]
    rows = [("controller loop rate, grasp (asked 300 Hz)", gc["loop_rate_hz"], "Hz"),
            ("jitter p50 / p99, grasp", f"{v(gc['jitter_p50_ms'])} / {v(gc['jitter_p99_ms'])}",
             "ms"),
            ("deadline misses, grasp (ticks > 1 period late)", gc["deadline_misses"],
             f"of {gc['ticks']}"),
            ("command -> status round trip p50 / p99, grasp",
             f"{v(gc['round_trip_p50_ms'])} / {v(gc['round_trip_p99_ms'])}", "ms"),
            ("AFIM force error / F_d (worst finger)", 100 * gc["force_ss_error_rel"], "%"),
            ("status rate heard by a listener, grasp (asked 300 Hz)",
             g["listener_status_rate_hz"], "Hz"),
            ("driver real-time rate while commanded, grasp",
             g["driver"].get("realtime_rate_commanded"), ""),
            ("driver time lost behind the wall clock while commanded, grasp",
             g["driver"].get("time_lost_commanded_s"), "s"),
            ("driver CPU per simulated second, grasp", g["driver"]["cpu_s_per_sim_s"], "s"),
            ("controller CPU per second, grasp", gc["cpu_s_per_s"], "s"),
            ("controller loop rate, joints", jc["loop_rate_hz"], "Hz"),
            ("driver real-time rate while commanded, joints (the hand alone)",
             j["driver"].get("realtime_rate_commanded"), ""),
            ("jitter p50 / p99, joints", f"{v(jc['jitter_p50_ms'])} / {v(jc['jitter_p99_ms'])}",
             "ms"),
            ("HOSM final error, joints", jc["final_error_rad"], "rad"),
            ("killed controller: last command -> all idle (listener)",
             k["listener_idle_after_last_command_ms"], "ms"),
            ("killed controller: the driver's idle after its last command",
             1e3 * k["driver"]["idle_after_s"], "ms"),
            ("driver real-time rate while commanded, killed run",
             k["driver"].get("realtime_rate_commanded"), ""),
            ("object's motion from the last command to the end, killed run",
             k.get("object_moved_after_last_command_mm"), "mm")]
    return [f"| {label} | {v(value)} | {unit} |" for label, value, unit in rows]


def run_block(doc: dict) -> str:
    return "\n".join([f"Preset `{doc['preset']}`, URL `{doc['url']}`, {doc['cpus']} cores, "
                      f"load average {v(doc['load_average_1min_before'])} before and "
                      f"{v(doc['load_average_1min_after'])} after.", "",
                      "| measure | value | unit |", "|---|---|---|", *_run_rows(doc)])


def sockets_block(doc: dict) -> str:
    out = ["| process | local address | remote |", "|---|---|---|"]
    net = {"driver-sim": doc["grasp"]["driver"]["network"],
           "grasp --lcm": doc["grasp"]["controller_network"]}
    for name, n in net.items():
        out += [f"| {name} | {s['local']} | {s['remote']} |" for s in n["udp_sockets"]]
    n = net["driver-sim"]
    joined = ", ".join(n["group_joined_on"]) or "none"
    out += ["", f"The group is joined on: {joined}. Its route on the measuring host: "
            f"`{n['group_route'] or 'unknown'}`."]
    return "\n".join(out)


def collect_loop_tune(dirs) -> dict:
    """{law: docs_tuning.study_entry} of each ``bh-drake tune`` folder of a loop
    cell (sweeps/tune/loop_*.yaml), with its config and its loop (s)."""
    out = {}
    for d in map(Path, dirs):
        summary = json.loads((d / "summary.json").read_text())
        spec = yaml.safe_load((d / "spec.yaml").read_text())
        out[summary["controller"]] = {
            **study_entry(summary), "config": spec.get("config"),
            "loop": {"period_s": spec["base"]["loop.period"],
                     "delay_s": spec["base"]["loop.delay"]}}
    return dict(sorted(out.items()))


def write_loop_tune(dirs, root: Path = Path(".")) -> Path:
    path = root / LOOP_TUNE
    path.write_text(json.dumps(collect_loop_tune(dirs), indent=1, sort_keys=True) + "\n")
    return path


def loop_tune_block(doc: dict) -> str:
    """The loop cell's tuning studies: per law, the held-out success of the
    preset's gains and of the tuned ones (Wilson 95% intervals)."""
    out = ["| law | config | period / delay | budget (trials x draws) | held-out success, "
           "preset's gains | held-out success, tuned | tuned gains |",
           "|---|---|---|---|---|---|---|"]
    for law, e in doc.items():
        loop, b = e["loop"], e["budget"]
        out.append(f"| `{law}` | `{e['config']}` | {v(1e3 * loop['period_s'])} ms / "
                   f"{v(1e3 * loop['delay_s'])} ms | {b['trials']} x {b['samples']} | "
                   f"{rate(e['heldout']['default'])} | {rate(e['heldout']['tuned'])} | "
                   f"{gains_text(e['tuned_gains'])} |")
    first = next(iter(doc.values()))
    out += ["", f"Held out on {first['heldout']['samples']} draws (seed "
            f"{first['heldout']['seed']})."]
    return "\n".join(out)


def driver_step_block(doc: dict, top: int = 6) -> str:
    """benchmarks/bench_driver.py's figures: the driver's step, unpaced, by window,
    and the Python callbacks of its last window by own time."""
    step_us = 1e6 * doc["time_step_s"]
    out = [f"Config `{doc['config']}`, {doc['cpus']} cores, load average "
           f"{v(doc['load_average_1min'])}; a plant step is {v(step_us)} us of simulated "
           "time, so real time needs less wall time than that a step.", "",
           "| window | wall us a step | CPU us a step | Python us a step |", "|---|---|---|---|"]
    out += [f"| {name} (t = {v(w['t'][0])} to {v(w['t'][1])} s) | {v(w['us_per_step'])} | "
            f"{v(w['cpu_us_per_step'])} | {v(w['python_us_per_step'])} |"
            for name, w in doc["windows"].items()]
    name, last = list(doc["windows"].items())[-1]
    out += ["", f"The Python callbacks of `{name}` by own time:", "",
            "| callback | us a step | calls a step |", "|---|---|---|"]
    out += [f"| `{e['callback']}` | {v(e['us_per_step'])} | {v(e['calls_per_step'])} |"
            for e in last["top"][:top]]
    return "\n".join(out)


def lockstep_block(doc: dict) -> str:
    """The grasp in lockstep against cfg.loop at the same period, per delay."""
    ls = doc["lockstep"]
    out = [f"Preset `{doc['preset']}`, {doc['law'].upper()}, period {v(doc['period_ms'])} ms. "
           f"In lockstep: force error {v(100 * ls['force_ss_error_rel'])}% of F_d, round trip "
           f"{v(ls['round_trip_p50_ms'])} ms of simulated time, the first command (stamped 0) "
           f"applied at {v(1e3 * ls['first_command_applied_s'])} ms.", "",
           "| cfg.loop delay (ms) | force error / F_d | largest q difference (rad) | largest v "
           "difference (rad/s) | largest object position difference (mm) | first instant "
           "that differs (ms) |", "|---|---|---|---|---|---|"]
    for r in doc["rows"]:
        first = "none" if r["first_differing_s"] is None else v(1e3 * r["first_differing_s"])
        out.append(f"| {v(r['delay_ms'])} | {v(100 * r['force_ss_error_rel'])}% | "
                   f"{v(r['max_q_diff_rad'])} | {v(r['max_v_diff_rad_s'])} | "
                   f"{v(r['max_object_position_diff_mm'])} | {first} |")
    return "\n".join(out)


def hardware_blocks(root: Path = Path(".")) -> dict:
    """{block name: body} of docs/hardware.md, from the files that exist."""
    blocks = {}
    if (root / STUDY).exists():
        blocks["loop_map"] = study_block(json.loads((root / STUDY).read_text()))
    if (root / LOOP).exists():
        doc = json.loads((root / LOOP).read_text())
        blocks.update(lcm_run=run_block(doc), sockets=sockets_block(doc))
    if (root / LOOP_TUNE).exists():
        blocks["loop_tune"] = loop_tune_block(json.loads((root / LOOP_TUNE).read_text()))
    if (root / LOCKSTEP).exists():
        blocks["lockstep_vs_loop"] = lockstep_block(json.loads((root / LOCKSTEP).read_text()))
    if (root / DRIVER_STEP).exists():
        blocks["driver_step"] = driver_step_block(json.loads((root / DRIVER_STEP).read_text()))
    for _, made in unchecked_hands():
        if made.lcm() is not None:
            blocks.update(made.lcm().doc_blocks(root))
    return blocks

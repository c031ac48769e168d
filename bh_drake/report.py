"""Console summaries: controller by metric, with the paper's claim beside it."""

TORQUE_CLAIMS = {
    "peak_torque_nm": "(not given; the actuators give 3 N m)",
    "saturated_fraction": "(not given; share of steps at an effort limit)",
}

JOINT_CLAIMS = {
    "settling_time_s": "HOSM settles quicker than CTC (Figs 3-4)",
    "overshoot_rad": "HOSM overshoots less than CTC (Figs 3-4)",
    "final_error_rad": "HOSM tracks well under disturbance (Figs 3-4)",
    "rms_error_rad": "(not given)",
    "torque_tv": "SMC chatters, HOSM chattering 'completely eliminated' (Fig 5)",
    **TORQUE_CLAIMS,
}

GRASP_CLAIMS = {
    "force_ss_error_n": "IMC leaves a steady-state error, AFIM minimises it (Fig 8)",
    "force_overshoot_n": "AFIM reduces the overshoot (Fig 8)",
    "force_rise_time_s": "(not given)",
    "min_friction_margin_n": "(not given; > 0 means no slip)",
    "slipped": "(not given; a contact force left its friction cone)",
    "object_drift_mm": "(not given; the object held still on its support)",
    "support_removed_drift_mm": "(not given; the hand alone holds it)",
    "object_dropped": "(the object is held)",
    **TORQUE_CLAIMS,
}

MANIPULATION_CLAIMS = {
    "pos_rms_mm": "CTC errors large; HOSM improved (Fig 6)",
    "pos_final_mm": "HOSM converges to zero, CTC not on some axes (Fig 6)",
    "ori_rms_rad": "CTC errors large; HOSM improved (Fig 7)",
    "ori_final_rad": "HOSM converges to zero, CTC not on some axes (Fig 7)",
    "min_friction_margin_n": "(not given; > 0 means no slip)",
    "slipped": "(not given; a contact force left its friction cone)",
    "force_ss_error_n": "(grip held at F_d by AFIM while moving)",
    "object_dropped": "(the object is held)",
    **TORQUE_CLAIMS,
}

CLAIMS = {"joints": JOINT_CLAIMS, "grasp": GRASP_CLAIMS, "manipulate": MANIPULATION_CLAIMS}
PHASE_CLAIMS = {"approach": JOINT_CLAIMS, "grasp": GRASP_CLAIMS,
                "manipulate": MANIPULATION_CLAIMS}


def _cell(v) -> str:
    num = isinstance(v, (int, float)) and not isinstance(v, bool)
    return f"{v:>11.4g}" if num else f"{str(v):>11}"


def format_value(v) -> str:
    """A metric as the console tables print it (4 significant digits)."""
    return _cell(v).strip()


def format_table(metrics: dict, claims: dict) -> str:
    """Rows: the claims' metrics; columns: ``metrics``' keys (controllers)."""
    names = list(metrics)
    w = max(len(k) for k in claims)
    cw = max([11] + [len(n) for n in names])
    lines = [f"{'metric':<{w}}  " + "  ".join(f"{n:>{cw}}" for n in names) + "  paper"]
    for k in claims:
        vals = [_cell(metrics[n].get(k)).rjust(cw) for n in names]
        lines.append(f"{k:<{w}}  " + "  ".join(vals) + f"  {claims[k]}")
    return "\n".join(lines)


def print_table(experiment: str, metrics: dict) -> None:
    print(format_table(metrics, CLAIMS[experiment]))


def print_joint_table(metrics: dict) -> None:
    print_table("joints", metrics)


def print_grasp_table(metrics: dict) -> None:
    print_table("grasp", metrics)


def print_manipulation_table(metrics: dict) -> None:
    print_table("manipulate", metrics)


def print_pipeline_table(phases: dict) -> None:
    """The pipeline's phases, each a metric column for the one controller chain."""
    for phase, metrics in phases.items():
        print(f"-- {phase} --")
        print(format_table({"hosm+afim": metrics}, PHASE_CLAIMS[phase]))


def print_side_by_side(experiment: str, tuned: dict, paper: dict | None) -> None:
    """The tuned preset's controllers, then the paper preset's (``paper:NAME``)."""
    if experiment == "pipeline":
        print_pipeline_table(tuned)
        return
    columns = dict(tuned)
    if paper:
        columns.update({f"paper:{k}": v for k, v in paper.items()})
    print_table(experiment, columns)


BREAKAWAY_CLAIMS = {
    "breakaway_time_s": "(the proximal is stopped by the cylinder: the clutch breaks)",
    "breakaway_proximal_rad": "(where the proximal stopped)",
    "proximal_motion_broken_rad": "(0: the worm holds the proximal while broken)",
    "distal_closing_broken_rad": "(> 0: the distal keeps closing, wrapping the cylinder)",
    "coupling_error": "(distal / proximal vs 1/3 while engaged, relative)",
    "engaged_at_end": "(reopening past the breakaway resets the clutch)",
}


def print_breakaway_table(metrics: dict) -> None:
    """The breakaway demonstration: a column per finger."""
    print(format_table(metrics, BREAKAWAY_CLAIMS))

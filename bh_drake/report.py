"""Console summaries: controller by metric, with the paper's claim beside it."""

CLAIM_HEADER = "paper's claim"
PRESET_PREFIX = "paper preset: "      # the paper preset's columns, not its claims

TORQUE_CLAIMS = {
    "peak_torque_nm": "(not given; at most the hand's effort limit)",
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
    "object_translation_mm": "(not given; the object held still in the hand)",
    "object_rotation_deg": "(not given; the object held still in the hand)",
    "contact_slip_mm": "(not given; the contacts held where they are on the object)",
    "min_friction_margin_n": "(not given; a diagnostic of the contact model's friction)",
    "left_friction_cone": "(not given; a diagnostic: a contact force outside its cone)",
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
    "contact_slip_mm": "(not given; the contacts held where they are on the object)",
    "min_friction_margin_n": "(not given; a diagnostic of the contact model's friction)",
    "left_friction_cone": "(not given; a diagnostic: a contact force outside its cone)",
    "force_ss_error_n": "(grip held at F_d by AFIM while moving)",
    "object_dropped": "(the object is held)",
    **TORQUE_CLAIMS,
}

CLAIMS = {"joints": JOINT_CLAIMS, "grasp": GRASP_CLAIMS, "manipulate": MANIPULATION_CLAIMS}
PHASE_CLAIMS = {"approach": JOINT_CLAIMS, "grasp": GRASP_CLAIMS,
                "manipulate": MANIPULATION_CLAIMS}


def _cell(metrics: dict, key: str) -> str:
    """A metric's cell; a settling time that is the run's length when the run
    never settled (``settled`` False) is shown as not reached."""
    v = metrics.get(key)
    if key == "settling_time_s" and metrics.get("settled") is False:
        return f"> {v:.4g} (not settled)"
    return format_value(v)


def format_value(v) -> str:
    """A metric as the console tables print it (4 significant digits); README
    quotes it the same way (bh_drake.docs)."""
    num = isinstance(v, (int, float)) and not isinstance(v, bool)
    return f"{v:.4g}" if num else str(v)


def format_table(metrics: dict, claims: dict, claim_header: str = CLAIM_HEADER) -> str:
    """Rows: the claims' metrics; columns: ``metrics``' keys (controllers),
    each as wide as its header and cells, then the claims under ``claim_header``."""
    names = list(metrics)
    w = max(len(k) for k in claims)
    cells = {n: [_cell(metrics[n], k) for k in claims] for n in names}
    cw = {n: max([11, len(n)] + [len(c) for c in cells[n]]) for n in names}
    lines = [f"{'metric':<{w}}  " + "  ".join(f"{n:>{cw[n]}}" for n in names)
             + f"  {claim_header}"]
    for i, k in enumerate(claims):
        vals = [cells[n][i].rjust(cw[n]) for n in names]
        lines.append(f"{k:<{w}}  " + "  ".join(vals) + f"  {claims[k]}")
    return "\n".join(lines)


def with_effort_limit(claims: dict, effort_limit: float | None) -> dict:
    """``claims`` with the peak torque's note naming the hand's own effort limit
    (N m; None: the note stays hand-neutral)."""
    if effort_limit is None or "peak_torque_nm" not in claims:
        return claims
    return {**claims, "peak_torque_nm": f"(not given; the actuators give {effort_limit:g} N m)"}


def print_table(experiment: str, metrics: dict, effort_limit: float | None = None) -> None:
    print(format_table(metrics, with_effort_limit(CLAIMS[experiment], effort_limit)))


def print_joint_table(metrics: dict, effort_limit: float | None = None) -> None:
    print_table("joints", metrics, effort_limit)


def print_grasp_table(metrics: dict, effort_limit: float | None = None) -> None:
    print_table("grasp", metrics, effort_limit)


def print_manipulation_table(metrics: dict, effort_limit: float | None = None) -> None:
    print_table("manipulate", metrics, effort_limit)


def print_pipeline_table(phases: dict, effort_limit: float | None = None) -> None:
    """The pipeline's phases, each a metric column for the one controller chain."""
    for phase, metrics in phases.items():
        print(f"-- {phase} --")
        print(format_table({"hosm+afim": metrics},
                           with_effort_limit(PHASE_CLAIMS[phase], effort_limit)))


def print_side_by_side(experiment: str, tuned: dict, paper: dict | None,
                       effort_limit: float | None = None) -> None:
    """The tuned preset's controllers, then the paper preset's (``paper preset: NAME``)."""
    if experiment == "pipeline":
        print_pipeline_table(tuned, effort_limit)
        return
    columns = dict(tuned)
    if paper:
        columns.update({f"{PRESET_PREFIX}{k}": v for k, v in paper.items()})
    print_table(experiment, columns, effort_limit)


def refusal_cell(line) -> str:
    """A refusal's line as a table cell (None: it runs)."""
    return "runs (not refused)" if line is None else \
        "refused: " + line.replace("invalid config: ", "").replace("|", "/")

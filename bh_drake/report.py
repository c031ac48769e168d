"""Console summaries: controller by metric, with the paper's claim beside it."""

JOINT_CLAIMS = {
    "settling_time_s": "HOSM settles quicker than CTC (Figs 3-4)",
    "overshoot_rad": "HOSM overshoots less than CTC (Figs 3-4)",
    "final_error_rad": "HOSM tracks well under disturbance (Figs 3-4)",
    "rms_error_rad": "(not given)",
    "torque_tv": "SMC chatters, HOSM chattering 'completely eliminated' (Fig 5)",
}


def format_table(metrics: dict, claims: dict) -> str:
    names = list(metrics)
    keys = list(claims)
    w = max(len(k) for k in keys)
    lines = [f"{'metric':<{w}}  " + "  ".join(f"{n:>11}" for n in names) + "  paper"]
    for k in keys:
        vals = []
        for n in names:
            v = metrics[n].get(k)
            num = isinstance(v, (int, float)) and not isinstance(v, bool)
            vals.append(f"{v:>11.4g}" if num else f"{str(v):>11}")
        lines.append(f"{k:<{w}}  " + "  ".join(vals) + f"  {claims[k]}")
    return "\n".join(lines)


def print_joint_table(metrics: dict) -> None:
    print(format_table(metrics, JOINT_CLAIMS))


GRASP_CLAIMS = {
    "force_ss_error_n": "IMC leaves a steady-state error, AFIM minimises it (Fig 8)",
    "force_overshoot_n": "AFIM reduces the overshoot (Fig 8)",
    "force_rise_time_s": "(not given)",
    "min_friction_margin_n": "(not given; > 0 means no slip)",
    "object_dropped": "(the object is held)",
}


def print_grasp_table(metrics: dict) -> None:
    print(format_table(metrics, GRASP_CLAIMS))


MANIPULATION_CLAIMS = {
    "pos_rms_mm": "CTC errors large; HOSM improved (Fig 6)",
    "pos_final_mm": "HOSM converges to zero, CTC not on some axes (Fig 6)",
    "ori_rms_rad": "CTC errors large; HOSM improved (Fig 7)",
    "ori_final_rad": "HOSM converges to zero, CTC not on some axes (Fig 7)",
    "min_friction_margin_n": "(not given; > 0 means no slip)",
    "force_ss_error_n": "(grip held at F_d by AFIM while moving)",
    "object_dropped": "(the object is held)",
}

PHASE_CLAIMS = {"approach": JOINT_CLAIMS, "grasp": GRASP_CLAIMS,
                "manipulate": MANIPULATION_CLAIMS}


def print_manipulation_table(metrics: dict) -> None:
    print(format_table(metrics, MANIPULATION_CLAIMS))


def print_pipeline_table(phases: dict) -> None:
    """The pipeline's phases, each a metric column for the one controller chain."""
    for phase, metrics in phases.items():
        print(f"-- {phase} --")
        print(format_table({"hosm+afim": metrics}, PHASE_CLAIMS[phase]))

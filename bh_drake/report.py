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

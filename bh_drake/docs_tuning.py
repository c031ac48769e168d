"""The tuning studies a user reads, generated: docs/tuning.json (collected from
the study folders ``bh-drake tune`` wrote), docs/tuning.md and the claims
table's "tuned" column (``tuned_cell``).

    python -m bh_drake.docs tuning DIR...     # each DIR a study's --out folder

A study's entry keeps what a reader needs and nothing a rerun would change
for another reason: the law, the budget, the tuned gains and the held-out
success of the preset's gains and of best.yaml, with their Wilson intervals.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from . import report
from .experiments.table import EXPERIMENTS

TUNING = Path("docs/tuning.json")
TUNING_MD = Path("docs/tuning.md")
TUNING_FIGURES = Path("docs/tuning")
# The comparisons of the studies in sweeps/tune/, per experiment: the method, its
# variants (not baselines: the fixed-gain super-twisting is HOSM without its
# adaptation) and the baselines it is claimed to beat.
COMPARISONS = {"joints": ("hosm", ("hosm_fixed",), ("smc", "smc_adaptive", "ctc",
                                                    "ctc_integral")),
               "grasp": ("afim", (), ("imc",)), "manipulate": ("hosm", (), ("ctc",))}


def stem(experiment: str, config: str = "") -> str:
    """A comparison's name in sweeps/tune/ and docs/tuning/: the experiment on
    the default hand, ``CONFIG_EXPERIMENT`` on a hand's preset (its studies'
    spec ``config``)."""
    return f"{config}_{experiment}" if config else experiment


def group_key(experiment: str, config: str = "") -> str:
    """The prefix of a comparison's keys in docs/tuning.json: ``experiment``,
    or ``config/experiment`` on a hand's preset."""
    return f"{config}/{experiment}" if config else experiment


def hand_configs(tuning: dict, specs: Path = Path("sweeps/tune")) -> list[str]:
    """The presets other than the default with studies of their own: a spec
    named ``CONFIG_EXPERIMENT_LAW.yaml`` whose ``config`` is CONFIG, or an
    entry collected from one (other studies that name a config, such as the
    loop's, are not a hand's comparisons)."""
    found = {k.split("/")[0] for k in tuning if k.count("/") == 2}
    for path in specs.glob("*.yaml") if specs.is_dir() else ():
        doc = yaml.safe_load(path.read_text()) or {}
        config, experiment = doc.get("config"), doc.get("experiment")
        if config and experiment in COMPARISONS and path.stem.startswith(f"{config}_{experiment}_"):
            found.add(config)
    return sorted(found)


def laws(experiment: str) -> tuple[str, ...]:
    method, variants, baselines = COMPARISONS[experiment]
    return (method, *variants, *baselines)


def v(x) -> str:
    return report.format_value(x)


def study_entry(summary: dict) -> dict:
    h = summary.get("heldout") or {}
    best = summary.get("best") or {}
    return {"experiment": summary["experiment"], "controller": summary["controller"],
            "objective": summary["objective"], "budget": summary["budget"],
            "trials": summary["trials"], "trials_to_95": summary["trials_to_95"],
            "config": summary.get("config") or "",
            "default_gains": summary["default_gains"], "tuned_gains": best.get("gains"),
            "search": summary.get("search"),
            "tuning_score": best.get("objective"), "constraints": best.get("constraints"),
            "heldout": {"seed": h.get("seed"), "samples": h.get("samples"),
                        "default": h.get("default"), "tuned": h.get("tuned")}}


def _tied(trials: Path, summary: dict) -> tuple[int | None, dict | None]:
    """How many complete feasible trials scored the best trial's objective, and
    the span of each searched gain over them ({key: [least, largest]}): a
    tuned gain at a range's end among ties spread far from it is the
    tie-break's pick, not a best the range cut off."""
    best = (summary.get("best") or {}).get("objective")
    if best is None or not trials.exists():
        return None, None
    t = pd.read_parquet(trials)
    tied = t[(t["state"] == "COMPLETE") & t["feasible"] & (t["objective"] == best)]
    spans = {k: [float(tied[k].min()), float(tied[k].max())]
             for k in (summary.get("search") or {}) if k in tied}
    return int(len(tied)), spans


def _heldout_metrics(path: Path, entry: dict) -> dict | None:
    """{metric: {median, p95}} over the tuned gains' held-out draws of each
    metric the success criterion bounds by a number (not an equality): what
    tells two laws apart when both pass every draw."""
    if not path.exists():
        return None
    law = json.loads(path.read_text())["controllers"].get(entry["controller"]) or {}
    bounded = [m for m, b in (entry.get("success") or {}).items()
               if isinstance(b, dict) and ({"max", "min"} & set(b))]
    return {m: {k: law["metrics"][m][k] for k in ("median", "p95")}
            for m in bounded if m in law.get("metrics", {})} or None


def metrics_note(entries: dict) -> str:
    """'Over the tuned gains' held-out draws, ...': each law's medians (and
    95th percentiles) of the bounded success metrics, where recorded."""
    said = [f"`{law}` " + ", ".join(f"`{m}` {v(x['median'])} ({v(x['p95'])})"
                                    for m, x in e["heldout"]["tuned_metrics"].items())
            for law, e in entries.items() if e["heldout"].get("tuned_metrics")]
    if not said:
        return ""
    return ("Over the tuned gains' held-out draws, the bounded metrics' medians (95th "
            "percentiles): " + "; ".join(said) + ".")


def collect_tuning(dirs, docs: Path = Path("docs")) -> dict:
    """{experiment/controller: entry} from each study folder's summary.json; the
    history and Pareto figures copied into docs/tuning/."""
    out = {}
    figures = docs / TUNING_FIGURES.name
    figures.mkdir(parents=True, exist_ok=True)
    for d in map(Path, dirs):
        summary = json.loads((d / "summary.json").read_text())
        entry = study_entry(summary)
        name = f"{stem(entry['experiment'], entry['config'])}_{entry['controller']}"
        if (d / "spec.yaml").exists():      # the criterion it was judged by
            entry["success"] = yaml.safe_load((d / "spec.yaml").read_text()).get("success")
        entry["tied_trials"], entry["tied_spans"] = _tied(d / "trials.parquet", summary)
        metrics = _heldout_metrics(d / "heldout" / "tuned" / "summary.json", entry)
        if metrics:
            entry["heldout"]["tuned_metrics"] = metrics
        out[f"{group_key(entry['experiment'], entry['config'])}/{entry['controller']}"] = entry
        for fig in ("history", "pareto"):
            src = d / "figures" / f"{fig}.png"
            if src.exists():
                shutil.copyfile(src, figures / f"{name}_{fig}.png")
    return dict(sorted(out.items()))


def rate(cell: dict | None) -> str:
    """``k/n [lo, hi]`` of a held-out sweep."""
    if not cell:
        return "not run"
    lo, hi = cell["interval"]
    return f"{cell['successes']}/{cell['n']} [{lo:.2f}, {hi:.2f}]"


def _entries(tuning: dict, experiment: str, config: str = "") -> dict:
    key = group_key(experiment, config)
    return {law: tuning[f"{key}/{law}"] for law in laws(experiment) if f"{key}/{law}" in tuning}


def separation(entries: dict, experiment: str) -> str:
    """Whether the method's held-out interval lies above every tuned
    baseline's (and where a baseline's lies above it, or they overlap); then
    each variant against the method."""
    method, variants, baselines = COMPARISONS[experiment]
    cells = {law: e["heldout"]["tuned"] for law, e in entries.items() if e["heldout"]["tuned"]}
    if method not in cells:
        return ""
    lo, hi = cells[method]["interval"]
    others = {law: cells[law]["interval"] for law in baselines if law in cells}
    if not others:
        return ""
    if all(lo > o[1] for o in others.values()):
        text = f"{method} ahead of every tuned baseline ({', '.join(others)})"
    elif [law for law, o in others.items() if o[0] > hi]:
        ahead = [law for law, o in others.items() if o[0] > hi]
        text = f"{', '.join(ahead)} ahead of {method}: the claim does not hold tuned"
    else:
        overlap = [law for law, o in others.items() if not lo > o[1]]
        text = f"{method}'s interval overlaps {', '.join(overlap)}'s"
    for v in variants:
        if v in cells:
            vlo, vhi = cells[v]["interval"]
            rel = f"below {method}" if vhi < lo else f"above {method}" if vlo > hi else \
                f"its interval overlapping {method}'s"
            text += f"; the variant {v}, tuned, {rel}"
    return text


def tuned_cell(tuning: dict, experiment: str, metric: str | None = None) -> str:
    """The claims table's tuned column for one comparison; with ``metric``,
    each law's held-out median of it too (where recorded)."""
    entries = _entries(tuning, experiment)
    if not entries:
        return f"not run (`sweeps/tune/{experiment}_*.yaml`)"
    def median(e):
        m = (e["heldout"].get("tuned_metrics") or {}).get(metric)
        return f", median `{metric}` {v(m['median'])}" if m else ""
    text = "; ".join(f"{law} {rate(e['heldout']['tuned'])}{median(e)}"
                     for law, e in entries.items())
    missing = [law for law in laws(experiment) if law not in entries]
    more = f"; not run: {', '.join(missing)}" if missing else ""
    verdict = separation(entries, experiment)
    return (f"{text}{more}" + (f": {verdict}" if verdict else "") + stale_note(entries, experiment)
            + budget_note(entries) + ranges_note(entries, experiment))


# The success metric every grasp and object-space study bounded until the slip was
# read from the motion (docs/design.md item 28); no spec bounds it now.
RETIRED = "slipped"


def stale_note(entries: dict, experiment: str, specs: Path = Path("sweeps/tune"),
               config: str = "") -> str:
    """' (tuned and held out on ...)' for the studies whose entry records no
    criterion and whose spec no longer bounds what they were judged by."""
    stale = []
    for law, e in entries.items():
        spec = specs / f"{stem(experiment, config)}_{law}.yaml"
        # Only an experiment with a friction cone to read could have bounded it.
        if "success" in e or not spec.exists() or \
                "left_friction_cone" not in EXPERIMENTS[experiment].metrics:
            continue
        if RETIRED not in yaml.safe_load(spec.read_text()).get("success", {}):
            stale.append(law)
    if not stale:
        return ""
    return (f" (tuned and held out on the criterion of its day, with the friction cone's "
            f"`{RETIRED}`: {', '.join(stale)}; not re-run)")


def budget_note(entries: dict) -> str:
    """' (the budgets differ: ...)' when the comparison's studies did not all
    run on the same trials x draws (a re-run study at a larger budget beside
    one not re-run): the comparison is not on equal terms until both are."""
    budgets = {law: (e["budget"]["trials"], e["budget"]["samples"])
               for law, e in entries.items() if "budget" in e}
    if len(set(budgets.values())) < 2:
        return ""
    return (" (the budgets differ, " + ", ".join(f"{law} {t} x {n}" for law, (t, n)
                                                 in budgets.items())
            + ": not on equal terms until each runs at the largest)")


def gains_text(gains: dict | None) -> str:
    if not gains:
        return "none feasible"
    return ", ".join(f"`{k.split('.', 1)[1]}` {v(x)}" for k, x in gains.items())


# Of a range's width (its log width for loguniform), the nearness to an end at
# which a tuned gain is said to sit at the edge: the search may have wanted more.
EDGE_SHARE = 0.05


def at_edge(entry: dict) -> str:
    """The tuned gains within EDGE_SHARE of their searched range's ends, as
    '`key` at the upper end (high)'; '' if none; 'not recorded' for an entry
    collected before the ranges were."""
    search, gains = entry.get("search"), entry.get("tuned_gains") or {}
    if search is None:
        return "not recorded"
    said = []
    for key, x in gains.items():
        ((kind, values),) = search[key].items()
        if kind not in ("uniform", "loguniform", "int"):
            continue
        scale = np.log if kind == "loguniform" else float
        lo, hi, at = scale(values[0]), scale(values[1]), scale(x)
        for end, name, bound in ((lo, "lower", values[0]), (hi, "upper", values[1])):
            if abs(at - end) <= EDGE_SHARE * (hi - lo):
                said.append(f"`{key.split('.', 1)[1]}` at the {name} end ({v(bound)})")
    return ", ".join(said)


def ranges_note(entries: dict, experiment: str, specs: Path = Path("sweeps/tune"),
                config: str = "") -> str:
    """' (... searched other ranges than its spec's now: ...; not re-run)' for
    the studies whose recorded ranges differ from their spec's."""
    moved = []
    for law, e in entries.items():
        spec = specs / f"{stem(experiment, config)}_{law}.yaml"
        if e.get("search") is None or not spec.exists():
            continue
        now = yaml.safe_load(spec.read_text())["tune"]["gains"]
        changed = [k.split(".", 1)[1] for k in now if e["search"].get(k) != now[k]]
        if changed:
            moved.append(f"{law} ({', '.join(f'`{k}`' for k in changed)})")
    if not moved:
        return ""
    return (f" (searched other ranges than their specs' now: {', '.join(moved)}; not re-run "
            f"on the new ranges)")


def _ties_text(e: dict) -> str:
    n = e.get("tied_trials")
    if not n or n < 2:
        return ""
    spans = e.get("tied_spans") or {}
    over = ", ".join(f"`{k.split('.', 1)[1]}` {v(lo)}-{v(hi)}" for k, (lo, hi) in spans.items())
    return (f" ({n} trials tie at the best score on the study's draws"
            + (f", over {over}" if over else "")
            + "; the tuned gains are the tie-break's pick: the most margin to the "
            "constraints, then to the success bounds)")


def tuning_md(tuning: dict) -> str:
    out = ["# Tuning studies", "",
           "Generated from `docs/tuning.json` by `python -m bh_drake.docs render`; the file is "
           "collected from the study folders by `python -m bh_drake.docs tuning DIR...`. Each "
           "law of a comparison is tuned by `bh-drake tune sweeps/tune/EXPERIMENT_LAW.yaml` "
           "(on a hand's preset, `CONFIG_EXPERIMENT_LAW.yaml`) on "
           "the same budget (trials x draws) and the same draws of the uncertainty, then its "
           "preset's gains and its `best.yaml` are run on fresh draws (another seed): the "
           "held-out success rates below, with Wilson 95 % intervals, are the result; the "
           "tuning score is not.", ""]
    for experiment in COMPARISONS:
        out += _comparison_md(tuning, experiment, "")
    for config in hand_configs(tuning):
        for experiment in COMPARISONS:
            out += _comparison_md(tuning, experiment, config)
    return "\n".join(out)


def _comparison_md(tuning: dict, experiment: str, config: str) -> list[str]:
    """One comparison's section: its studies' table, the held-out verdict and
    notes, and their figures."""
    entries, name = _entries(tuning, experiment, config), stem(experiment, config)
    out = [f"## {experiment}" + (f" on `--config {config}`" if config else ""), ""]
    if not entries:
        return out + [f"Not run yet: `sweeps/tune/{name}_*.yaml`.", ""]
    out += ["| law | budget (trials x draws) | held-out success, preset's gains | "
            "held-out success, tuned | trials to 95 % of the best | tuned gains | "
            "at a searched range's end |",
            "|---|---|---|---|---|---|---|"]
    for law, e in entries.items():
        b = e["budget"]
        out.append(f"| `{law}` | {b['trials']} x {b['samples']} | "
                   f"{rate(e['heldout']['default'])} | {rate(e['heldout']['tuned'])} | "
                   f"{v(e['trials_to_95'])} | {gains_text(e['tuned_gains'])} | "
                   f"{at_edge(e) or 'none'}{_ties_text(e)} |")
    verdict, first = separation(entries, experiment), next(iter(entries.values()))
    out += ["", f"Held out on {first['heldout']['samples']} draws "
            f"(seed {first['heldout']['seed']})"
            + (f": {verdict}" if verdict else "")
            + stale_note(entries, experiment, config=config) + budget_note(entries)
            + ranges_note(entries, experiment, config=config) + ".", ""]
    if metrics_note(entries):
        out += [metrics_note(entries), ""]
    out += [f"![{name} {law} {fig}](tuning/{name}_{law}_{fig}.png)"
            for law in entries for fig in ("history", "pareto")
            if (TUNING_FIGURES / f"{name}_{law}_{fig}.png").exists()]
    return out + [""]


def load_tuning(path: Path = TUNING) -> dict:
    return json.loads(path.read_text()) if path.exists() else {}


def write_tuning(dirs, path: Path = TUNING) -> Path:
    """Writes the studies of ``dirs`` into ``path``: each replaces its own
    experiment/controller entry, the other entries are kept (a re-run study
    does not drop the ones not re-run)."""
    kept = json.loads(path.read_text()) if path.exists() else {}
    kept.update(collect_tuning(dirs, path.parent))
    path.write_text(json.dumps(dict(sorted(kept.items())), indent=1, sort_keys=True) + "\n")
    return path

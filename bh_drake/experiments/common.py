"""Writing an experiment's outputs: metrics.json, log.npz."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..config import Config, to_dict


class ExperimentFailed(RuntimeError):
    """A run stopped early (divergence, object lost); its outputs were written."""


def run_status(runs: dict) -> dict:
    """{controller: "ok" or the message it stopped with}, for metrics.json."""
    return {k: ("ok" if r["ok"] else r["message"]) for k, r in runs.items()}


def raise_if_failed(runs: dict) -> None:
    """After the outputs are written: ExperimentFailed naming every run that stopped."""
    failures = {k: r["message"] for k, r in runs.items() if not r["ok"]}
    if failures:
        raise ExperimentFailed("; ".join(f"{k}: {m}" for k, m in failures.items()))


def write_metrics(out: Path, experiment: str, cfg: Config, controllers: dict,
                  extra: dict | None = None) -> dict:
    doc = {"experiment": experiment, "config": to_dict(cfg), "controllers": controllers}
    if extra:
        doc.update(extra)
    out.mkdir(parents=True, exist_ok=True)
    (out / "metrics.json").write_text(json.dumps(doc, indent=2, default=_jsonable) + "\n")
    return doc


def _jsonable(x):
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.ndarray):
        return x.tolist()
    raise TypeError(type(x))


def _replay(out, meshcat, name):
    """Where a run's Meshcat replay goes (None without a Meshcat or an output folder)."""
    return None if meshcat is None or out is None else Path(out) / f"replay_{name}.html"


def _copy_first_replay(out, meshcat, names) -> None:
    """``replay.html`` is the first controller's run (the paper's method)."""
    if meshcat is None or out is None or not names:
        return
    first = Path(out) / f"replay_{names[0]}.html"
    if first.exists():
        (Path(out) / "replay.html").write_text(first.read_text())

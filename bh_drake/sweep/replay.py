"""Rerunning one row of a sweep: the same sample (redrawn from DIR/spec.yaml
and its sample_id), the same controller, in this process, into
DIR/replay/SAMPLE_ID/ with the experiment's own figures and metrics.json
(and, with a Meshcat, its replay.html), then compared with the stored row.

Replaying a row whose status is ``crashed`` runs the code that killed its
workers in this process.
"""
from __future__ import annotations

import json
from pathlib import Path

from ..config import ConfigError, to_dict
from ..experiments.table import run_plain
from .results import cell, is_missing, metric_names, read_table
from .sampling import draw_sample, n_samples, sample_config
from .spec import SpecError, load_spec
from .task import one_line, with_controller


def stored_row(out, sample_id: int, controller: str) -> dict | None:
    """The row of (sample_id, controller) as written (None if there is none)."""
    table = read_table(out)
    if table is None:
        return None
    for row in table.to_pylist():
        if row["sample_id"] == sample_id and row["controller"] == controller:
            return row
    return None


def _equal(a, b) -> bool:
    if is_missing(a) or is_missing(b):
        return is_missing(a) and is_missing(b)
    return a == b


def compare(stored: dict | None, replayed: dict, keys) -> list[str]:
    """The keys whose replayed value differs from the stored one (== exactly;
    null and NaN are equal to each other)."""
    if stored is None:
        return []
    return [k for k in keys if not _equal(stored.get(k), replayed.get(k))]


def _run(spec, sample, controller: str, meshcat, dest: Path) -> dict:
    """{"status", "message", **metrics} of the rerun (status error if it raised)."""
    try:
        cfg = sample_config(spec, sample)
    except ConfigError as e:
        raise SpecError(f"sample {sample.sample_id}: {e}") from None
    config = with_controller(spec.experiment, to_dict(cfg), controller)
    try:
        run = run_plain(spec.experiment, config, [controller], out=dest,
                        meshcat=meshcat)[controller]
    except Exception as e:          # the row may be an error row: compare its message
        return {"status": "error", "message": one_line(e)}
    return {"status": "ok", "message": str(run.status.message),
            **{m: cell(run.metrics.get(m)) for m in metric_names(spec.experiment)}}


def replay_sample(out, sample_id: int, controller: str | None = None, meshcat=None) -> dict:
    """Reruns row (sample_id, controller; default the spec's first) of the
    sweep in ``out``; writes and returns DIR/replay/SAMPLE_ID/replay.json:
    the parameters, the replayed and stored metrics, and ``match`` (every
    metric, the status and the parameters equal to the stored row's)."""
    out = Path(out)
    spec = load_spec(out / "spec.yaml")
    if not 0 <= sample_id < n_samples(spec):
        raise SpecError(f"sample id {sample_id} (allowed: 0 to {n_samples(spec) - 1})")
    controller = controller or spec.controllers[0]
    if controller not in spec.controllers:
        raise SpecError(f"--controller {controller!r} (allowed: "
                        f"{', '.join(spec.controllers)})")
    sample = draw_sample(spec, sample_id)
    dest = out / "replay" / str(sample_id)
    dest.mkdir(parents=True, exist_ok=True)
    replayed = _run(spec, sample, controller, meshcat, dest)
    replayed.update(sample.params)
    stored = stored_row(out, sample_id, controller)
    keys = ["status", *metric_names(spec.experiment), *sample.params]
    differ = compare(stored, replayed, keys)
    doc = {"sample_id": sample_id, "controller": controller, "parameters": sample.params,
           "replayed": replayed, "stored": stored, "stored_row_found": stored is not None,
           "match": stored is not None and not differ, "differ": differ}
    (dest / "replay.json").write_text(json.dumps(doc, indent=2, default=str) + "\n")
    return doc


def describe(doc: dict) -> str:
    """One line: whether the replay reproduced the stored row."""
    head = f"replay of sample {doc['sample_id']} ({doc['controller']})"
    if not doc["stored_row_found"]:
        return f"{head}: no stored row to compare with (the sweep has not run it yet)"
    if doc["match"]:
        return f"{head}: metrics match the stored row exactly"
    parts = [f"{k}: stored {doc['stored'].get(k)!r}, replayed {doc['replayed'].get(k)!r}"
             for k in doc["differ"]]
    return f"{head}: DIFFERS from the stored row ({'; '.join(parts)})"

"""Sweep rows, and the Parquet part files they are written to as they arrive.

One row per (sample, controller), columns in this order: ``sample_id``,
``seed`` (the spec's; with sample_id it reproduces the draw), each sampled
parameter under its dotted config key, ``controller``, ``status`` (ok |
error | crashed), ``success``, every metric of the experiment
(``bh_drake.experiments.table.EXPERIMENTS``' metrics; float64, true/false as 1.0/0.0,
null when the run has none),
``wall_s`` (s, the task's wall time on its worker; null if it crashed),
``message``, ``bh_drake_version``, ``drake_version``, ``git_sha``.

Part files are ``DIR/results/part-NNNNNN.parquet``, each written under a
hidden temporary name (``.part-NNNNNN.parquet.tmp``, which readers of the
folder ignore) and renamed into place, so a part is either whole or absent.
"""
from __future__ import annotations

import math
import os
import time
from pathlib import Path

from ..experiments.table import EXPERIMENTS
from .spec import Spec, load_spec, success_of

STATUSES = ("ok", "error", "crashed")
VERSION_COLUMNS = ("bh_drake_version", "drake_version", "git_sha")
RESULTS = "results"


def metric_names(experiment: str) -> tuple[str, ...]:
    return EXPERIMENTS[experiment].metrics


def columns(spec: Spec) -> list[str]:
    """The rows' column names, in order."""
    return list(schema(spec).names)


def cell(v):
    """A metric as a Parquet cell, float64: numbers (ints exactly below 2**53)
    and true/false as 1.0/0.0; None, and any value that is not a number, null."""
    if hasattr(v, "item") and getattr(v, "shape", None) == ():
        v = v.item()
    if isinstance(v, (bool, int, float)):
        return float(v)
    return None


def _parameter_type(p):
    import pyarrow as pa                  # heavy: only when rows are read or written
    if p.kind not in ("choice", "grid"):
        return pa.float64()
    if all(isinstance(v, bool) for v in p.values):
        return pa.bool_()
    if all(isinstance(v, str) for v in p.values):
        return pa.string()
    if all(isinstance(v, int) for v in p.values):
        return pa.int64()
    return pa.float64()


def schema(spec: Spec):
    """The rows' Arrow schema, fixed by the spec: every part file has it, so
    any Parquet reader (pandas.read_parquet of DIR/results) reads them as one."""
    import pyarrow as pa                  # heavy: only when rows are read or written
    fields = [("sample_id", pa.int64()), ("seed", pa.int64())]
    fields += [(p.key, _parameter_type(p)) for p in spec.parameters]
    fields += [("controller", pa.string()), ("status", pa.string()), ("success", pa.bool_())]
    fields += [(m, pa.float64()) for m in metric_names(spec.experiment)]
    fields += [("wall_s", pa.float64()), ("message", pa.string())]
    fields += [(c, pa.string()) for c in VERSION_COLUMNS]
    return pa.schema(fields)


def make_row(spec: Spec, sample, controller: str, outcome: dict) -> dict:
    """The row of one finished task: ``outcome`` is run_task's dict (or
    ``crashed_outcome``'s); success = status ok and every bound of the spec holds."""
    values = outcome.get("values") or {}
    metrics = {m: cell(values.get(m)) for m in metric_names(spec.experiment)}
    status = outcome["status"]
    row = {"sample_id": sample.sample_id, "seed": spec.seed, **sample.params,
           "controller": controller, "status": status,
           "success": status == "ok" and success_of(spec, metrics), **metrics,
           "wall_s": outcome.get("wall_s"), "message": outcome.get("message", "")}
    versions = outcome.get("versions") or {}
    row.update({k: versions.get(k, "") for k in VERSION_COLUMNS})
    return row


def crashed_outcome(allowed_failures, versions: dict) -> dict:
    """A task whose worker died on every attempt (Dask's KilledWorker). The
    message names no worker address or time, so the row is reproducible."""
    tries = f"{allowed_failures + 1} attempts" if isinstance(allowed_failures, int) \
        else "every attempt"
    return {"status": "crashed", "ok": False, "wall_s": None, "values": {},
            "message": f"KilledWorker: the worker process died on each of {tries}",
            "versions": versions}


def results_dir(out) -> Path:
    return Path(out) / RESULTS


def part_paths(out) -> list[Path]:
    return sorted(results_dir(out).glob("part-*.parquet"))


class PartWriter:
    """Buffers rows and writes a part file every ``flush_rows`` rows or
    ``flush_s`` seconds (checked by ``maybe_flush``), and on ``flush``."""

    def __init__(self, out, row_schema, flush_rows: int = 20, flush_s: float = 30.0):
        self.dir = results_dir(out)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.schema = row_schema
        self.flush_rows, self.flush_s = flush_rows, flush_s
        self.rows: list[dict] = []
        self.written = 0
        self._last = time.monotonic()
        self._index = _next_index(self.dir)

    def add(self, row: dict) -> None:
        self.rows.append(row)
        self.maybe_flush()

    def maybe_flush(self) -> None:
        if len(self.rows) >= self.flush_rows or \
                (self.rows and time.monotonic() - self._last >= self.flush_s):
            self.flush()

    def flush(self) -> Path | None:
        """Writes the buffered rows as the next part file (None if there are none)."""
        self._last = time.monotonic()
        if not self.rows:
            return None
        import pyarrow as pa                  # heavy: only when rows are read or written
        import pyarrow.parquet as pq          # heavy: only when rows are read or written
        table = pa.Table.from_pylist(self.rows, schema=self.schema)
        path = self.dir / f"part-{self._index:06d}.parquet"
        tmp = self.dir / f".{path.name}.tmp"
        pq.write_table(table, tmp)
        with open(tmp, "rb") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
        self._index += 1
        self.written += len(self.rows)
        self.rows = []
        return path


def _next_index(directory: Path) -> int:
    indices = [int(p.stem.split("-")[1]) for p in directory.glob("part-*.parquet")]
    return max(indices, default=-1) + 1


def read_table(out):
    """Every part file's rows as one pyarrow Table (None if there are none)."""
    import pyarrow as pa                  # heavy: only when rows are read or written
    import pyarrow.parquet as pq          # heavy: only when rows are read or written
    tables = [pq.read_table(p) for p in part_paths(out)]
    if not tables:
        return None
    return pa.concat_tables(tables, promote_options="default")


def load_results(out, dedupe: bool = True):
    """The rows as a pandas DataFrame sorted by (sample_id, controller)
    (partial sweeps included; empty if nothing was written)."""
    table = read_table(out)
    if table is None:
        table = _empty_table(out)
    df = table.to_pandas()
    if dedupe:
        df = df.drop_duplicates(["sample_id", "controller"], keep="first")
    return df.sort_values(["sample_id", "controller"], kind="stable").reset_index(drop=True)


def _empty_table(out):
    """No rows, with the columns of DIR/spec.yaml's sweep (or the fixed ones)."""
    import pyarrow as pa                  # heavy: only when rows are read or written
    spec_path = Path(out) / "spec.yaml"
    if spec_path.is_file():
        return schema(load_spec(spec_path)).empty_table()
    return pa.table({"sample_id": pa.array([], pa.int64()),
                     "controller": pa.array([], pa.string()),
                     "status": pa.array([], pa.string()), "success": pa.array([], pa.bool_())})


def done_rows(out) -> list[tuple[int, str, bool]]:
    """(sample_id, controller, success) of every row written."""
    import pyarrow.parquet as pq          # heavy: only when rows are read or written
    rows = []
    for p in part_paths(out):
        t = pq.read_table(p, columns=["sample_id", "controller", "success"])
        rows.extend(zip(*(t.column(c).to_pylist()
                          for c in ("sample_id", "controller", "success"))))
    return rows


def done_pairs(out) -> set[tuple[int, str]]:
    """The (sample_id, controller) pairs that have a row."""
    return {(sid, c) for sid, c, _ in done_rows(out)}


def is_missing(v) -> bool:
    """None or NaN: a metric the run does not have."""
    return v is None or (isinstance(v, float) and math.isnan(v))

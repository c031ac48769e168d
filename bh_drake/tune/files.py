"""What a tune writes in its folder, and how it is read back (``tune-report``
needs nothing else):

    DIR/spec.yaml          the tune spec as run (resume checks against it)
    DIR/journal.log        Optuna's journal storage: every trial's gains, state,
                           objective and scores; it survives a killed driver
    DIR/results/           the per-sample rows, a sweep's columns after ``trial``
    DIR/trials.parquet     one row per trial (``report``)
    DIR/best.yaml          the best feasible gains as a preset (--config DIR/best.yaml)
    DIR/summary.json       best trial, its interval, trials to 95 % of it, held-out rates
    DIR/figures/           history, gains, Pareto front
    DIR/heldout/{default,tuned}/   the held-out sweeps (tune.heldout)
"""
from __future__ import annotations

from pathlib import Path

from ..sweep.results import part_paths, schema
from ..sweep.spec import read_spec_yaml
from .spec import TuneSpec, parse_tune_spec

SPEC_FILE = "spec.yaml"
JOURNAL = "journal.log"
STUDY_NAME = "tune"
BEST = "best.yaml"
HELDOUT = "heldout"


def load_tune_spec(path) -> TuneSpec:
    """The checked TuneSpec of a YAML file (SpecError if it is missing or bad)."""
    return parse_tune_spec(read_spec_yaml(path), str(path))


def row_schema(spec: TuneSpec):
    """A sweep row's schema (bh_drake.sweep.results) with ``trial`` first."""
    import pyarrow as pa                  # heavy: only when rows are read or written
    base = schema(spec.sweep)
    return pa.schema([pa.field("trial", pa.int64()), *base])


def read_rows(out) -> dict[int, dict[int, dict]]:
    """{trial: {sample_id: row}} of every row written (the first of duplicates)."""
    import pyarrow.parquet as pq          # heavy: only when rows are read or written
    rows: dict[int, dict[int, dict]] = {}
    for p in part_paths(out):
        for row in pq.read_table(p).to_pylist():
            rows.setdefault(row["trial"], {}).setdefault(row["sample_id"], row)
    return rows


def open_storage(out):
    """Optuna's journal storage on DIR/journal.log (created if absent)."""
    import optuna                         # heavy: only when a study is opened
    from optuna.storages.journal import JournalFileBackend
    return optuna.storages.JournalStorage(JournalFileBackend(str(Path(out) / JOURNAL)))


def load_trials(out) -> list:
    """The study's FrozenTrials, in trial-number order ([] without a journal)."""
    import optuna                         # heavy: only when a study is opened
    if not (Path(out) / JOURNAL).is_file():
        return []
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        study = optuna.load_study(study_name=STUDY_NAME, storage=open_storage(out))
    except KeyError:
        return []
    return sorted(study.get_trials(deepcopy=False), key=lambda t: t.number)

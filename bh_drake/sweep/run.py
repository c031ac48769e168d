"""A sweep from its spec to its rows: check everything, draw every sample,
skip what a resumed sweep has, run the rest on Dask, write rows as they
arrive, then the report.

Output folder: ``DIR/spec.yaml`` (the spec as run: report, replay and
resume need only DIR), ``DIR/results/part-*.parquet``, ``DIR/summary.json``
and ``DIR/figures/`` (``report``).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..parallel import open_client, token_of
from .engine import finished, submit_runs
from .progress import SweepProgress
from .report import build_report
from .results import PartWriter, crashed_outcome, done_rows, make_row, part_paths, schema
from .sampling import check_controllers, check_spec_config, draw_samples, sample_configs
from .spec import Spec, SpecError, dump_spec, load_spec, parse_spec
from .task import versions

SPEC_FILE = "spec.yaml"


@dataclass(frozen=True)
class SweepOptions:
    """How a sweep runs (none of it changes its rows)."""
    samples: int | None = None     # random draws per grid cell (None: the spec's)
    workers: int | None = None     # local worker processes (None: the cores)
    scheduler: str | None = None   # an existing cluster, tcp://HOST:PORT
    resume: bool = False           # run only the rows DIR does not have
    dashboard: bool = False        # the local cluster's Dask dashboard
    quiet: bool = False            # no progress bar, no summary line
    report: bool = True            # DIR/summary.json and figures at the end
    flush_rows: int = 20           # rows are written every flush_rows rows ...
    flush_s: float = 30.0          # ... or every flush_s s, whichever comes first
    config: str | None = None      # a preset under the spec's base (None: the spec's)


@dataclass
class SweepPlan:
    """A checked sweep: its spec, samples with their config dicts, and the
    (sample_id, controller, success) rows already written (resume)."""
    spec: Spec
    out: Path
    samples: list
    configs: list
    done: list = field(default_factory=list)

    def todo(self) -> list[tuple[int, str, dict]]:
        have = {(sid, c) for sid, c, _ in self.done}
        return [(s.sample_id, c, cfg) for s, cfg in zip(self.samples, self.configs)
                for c in self.spec.controllers if (s.sample_id, c) not in have]


@dataclass
class SweepOutcome:
    out: Path
    total: int                 # (sample, controller) runs of the sweep
    skipped: int               # rows already there (resume)
    written: int               # rows this run wrote
    unfinished: int            # runs left without a row (the cluster lost them)
    statuses: dict             # status -> rows this run wrote


def _spec_of(spec, source_hint: str) -> tuple[Spec, str]:
    if isinstance(spec, Spec):
        return spec, source_hint
    if isinstance(spec, dict):
        return parse_spec(spec, source_hint), source_hint
    return load_spec(spec), str(spec)


def _resolve_spec(spec, out: Path, samples: int | None, resume: bool,
                  config: str | None = None) -> tuple[Spec, str]:
    """The spec to run: the given one (on preset ``config`` if given; checked
    against DIR/spec.yaml when resuming), or, with ``resume`` and no spec, the
    stored one."""
    stored_path = out / SPEC_FILE
    stored = load_spec(stored_path) if stored_path.is_file() else None
    if not resume and (stored is not None or part_paths(out)):
        raise SpecError(f"{out}: already holds a sweep (allowed: --resume to finish it, "
                        "or a new --out folder)")
    if spec is None:
        if stored is None:
            raise SpecError(f"{stored_path}: not found (allowed: a SPEC.yaml, or --resume "
                            "of a folder that a sweep wrote)")
        return stored.with_samples(samples).with_config(config), str(stored_path)
    given, source = _spec_of(spec, "spec")
    given = given.with_samples(samples).with_config(config)
    if stored is not None:
        if replace(given, samples=stored.samples) != stored:
            raise SpecError(f"{source}: differs from {stored_path} (allowed: the same spec "
                            "and config to resume; only samples may grow)")
        if given.samples < stored.samples:
            raise SpecError(f"{source}: samples {given.samples} (allowed: >= "
                            f"{stored.samples}, the stored sweep's)")
    return given, source


def plan_sweep(spec, out, samples: int | None = None, resume: bool = False,
               config: str | None = None) -> SweepPlan:
    """Everything checked before anything runs or is written (SpecError):
    the spec, its config keys and values, and every sample's config."""
    out = Path(out)
    spec, source = _resolve_spec(spec, out, samples, resume, config)
    check_spec_config(spec, source)
    drawn = draw_samples(spec)
    configs = sample_configs(spec, drawn, source)
    check_controllers(spec, drawn[0], source)
    done = done_rows(out) if resume else []
    return SweepPlan(spec, out, drawn, configs, done)


def run_sweep(spec, out, options: SweepOptions = SweepOptions()) -> SweepOutcome:
    """Runs the sweep ``spec`` (a path, plain data or Spec; None with
    ``options.resume``: DIR/spec.yaml) into ``out``. SpecError before anything
    runs if anything is wrong. A killed driver loses only the rows not yet
    written (``options.flush_rows``, ``options.flush_s``)."""
    o = options
    plan = plan_sweep(spec, out, o.samples, o.resume, o.config)
    plan.out.mkdir(parents=True, exist_ok=True)
    dump_spec(plan.spec, plan.out / SPEC_FILE)
    todo = plan.todo()
    total = len(plan.samples) * len(plan.spec.controllers)
    if not o.quiet:
        print(f"sweep {plan.spec.experiment}: {total} runs ({len(plan.samples)} samples x "
              f"{len(plan.spec.controllers)} controllers), {len(plan.done)} already done, "
              f"running {len(todo)}", file=sys.stderr, flush=True)
    outcome = _execute(plan, todo, o)
    outcome.total, outcome.skipped = total, len(plan.done)
    if o.report:
        build_report(plan.out)
    return outcome


def _execute(plan: SweepPlan, todo, o: SweepOptions) -> SweepOutcome:
    spec, by_id = plan.spec, {s.sample_id: s for s in plan.samples}
    writer = PartWriter(plan.out, schema(spec), o.flush_rows, o.flush_s)
    progress = SweepProgress(spec.controllers, len(plan.samples), plan.done, o.quiet)
    outcome = SweepOutcome(plan.out, 0, 0, 0, 0, {})
    driver_versions = versions()

    def idle():
        writer.maybe_flush()
        progress.refresh()
    try:
        if todo:
            with open_client(o.workers, o.scheduler, o.dashboard, o.quiet) as client:
                token = token_of(repr(spec.to_yaml()) + str(plan.out.resolve()))
                futures, runs = submit_runs(client, spec.experiment, todo, token)
                for fut, result, error in finished(futures, idle):
                    sid, ctrl = runs[fut.key]
                    result = _outcome(result, error, driver_versions)
                    if result is None:
                        outcome.unfinished += 1
                        continue
                    row = make_row(spec, by_id[sid], ctrl, result)
                    writer.add(row)
                    progress.add(row)
                    outcome.statuses[row["status"]] = outcome.statuses.get(row["status"], 0) + 1
    finally:
        writer.flush()
        progress.close()
    outcome.written = writer.written
    return outcome


def _outcome(result, error, driver_versions) -> dict | None:
    """The task's outcome; a KilledWorker becomes ``crashed``; any other
    failure of the cluster itself (a cancelled or lost future) None: no row,
    so ``--resume`` runs it again."""
    if error is None:
        return result
    # distributed is imported only once a sweep has run on it.
    from distributed import KilledWorker
    if isinstance(error, KilledWorker):
        return crashed_outcome(error.allowed_failures, driver_versions)
    return None

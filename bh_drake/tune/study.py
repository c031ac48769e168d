"""``bh-drake tune``: a controller's gains searched by Optuna over a sweep's
uncertainty, each trial's samples run as sweep tasks on one Dask cluster.

Every trial runs the same draws (``bh_drake.sweep.sampling``: they depend on
the spec's seed and the sample id only), so trials differ only in their
gains. As many trials as the cluster has workers are in flight at once (TPE
with a constant liar scores the pending ones); with one worker, one at a
time, so a seeded sampler gives the same trials on every run.

The study lives in Optuna's journal (DIR/journal.log). A trial's rows are
written (DIR/results/) before it is told, so a killed driver leaves its
unfinished trials RUNNING in the journal with some of their rows; ``resume``
finishes those trials (running only the samples without a row) before it asks
for new ones: no trial is lost, none is run twice.
"""
from __future__ import annotations

import math
import shutil
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..config import ConfigError, to_dict
from ..load import load_config
from ..parallel import open_client, token_of
from ..sweep.engine import finished
from ..sweep.results import PartWriter, crashed_outcome, make_row
from ..sweep.run import SweepOptions, run_sweep
from ..sweep.sampling import (check_controllers, check_spec_config, draw_samples, format_value,
                              sample_configs, sample_overrides)
from ..sweep.spec import SpecError, dump_spec
from ..sweep.task import run_task, versions
from .files import (BEST, HELDOUT, JOURNAL, SPEC_FILE, STUDY_NAME,
                    load_tune_spec, open_storage, read_rows, row_schema)
from .objective import trial_scores
from .report import build_tune_report, default_gains, is_default
from .spec import TuneSpec, check_tune_config, parse_tune_spec


@dataclass(frozen=True)
class TuneOptions:
    """How a study runs (none of it changes a trial's rows)."""
    trials: int | None = None      # the spec's trials otherwise
    workers: int | None = None     # local worker processes (None: the cores)
    scheduler: str | None = None   # an existing cluster, tcp://HOST:PORT
    resume: bool = False
    quiet: bool = False
    heldout: bool = True           # run the spec's held-out sweeps at the end
    flush_s: float = 30.0


@dataclass
class TunePlan:
    spec: TuneSpec
    out: Path
    samples: list
    source: str


def gain_overrides(params: dict) -> list[str]:
    return [f"{k}={format_value(v)}" for k, v in params.items()]


def trial_configs(plan: TunePlan, params: dict) -> list[dict]:
    """Every sample's config dict with the trial's gains (ConfigError if the
    config refuses them)."""
    sweep = plan.spec.sweep
    gains = gain_overrides(params)
    return [to_dict(load_config(sweep.config, sample_overrides(sweep, s) + gains))
            for s in plan.samples]


def _resolve(spec, out: Path, o: TuneOptions) -> tuple[TuneSpec, str]:
    stored_path = out / SPEC_FILE
    stored = load_tune_spec(stored_path) if stored_path.is_file() else None
    if not o.resume and (stored is not None or (out / JOURNAL).exists()):
        raise SpecError(f"{out}: already holds a study (allowed: --resume to go on, or a "
                        "new --out folder)")
    if spec is None:
        if stored is None:
            raise SpecError(f"{stored_path}: not found (allowed: a SPEC.yaml, or --resume of "
                            "a folder that a tune wrote)")
        return stored.with_trials(o.trials), str(stored_path)
    if isinstance(spec, TuneSpec):
        given, source = spec, "spec"
    elif isinstance(spec, dict):
        given, source = parse_tune_spec(spec), "spec"
    else:
        given, source = load_tune_spec(spec), str(spec)
    given = given.with_trials(o.trials)
    if stored is not None and replace(given, trials=stored.trials) != stored:
        raise SpecError(f"{source}: differs from {stored_path} (allowed: the same spec to "
                        "resume; only trials may change)")
    return given, source


def plan_tune(spec, out, options: TuneOptions = TuneOptions()) -> TunePlan:
    """Everything checked before anything runs or is written (SpecError)."""
    out = Path(out)
    spec, source = _resolve(spec, out, options)
    check_tune_config(spec, source)
    check_spec_config(spec.sweep, source)
    samples = draw_samples(spec.sweep)
    sample_configs(spec.sweep, samples, source)       # every draw, at the default gains
    check_controllers(spec.sweep, samples[0], source)
    if spec.sampler == "gp":
        _check_gp(source)
    return TunePlan(spec, out, samples, source)


def _check_gp(source: str) -> None:
    import importlib.util
    if importlib.util.find_spec("torch") is None:
        raise SpecError(f"{source}: tune sampler: 'gp' needs PyTorch, which bh_drake does "
                        "not install (allowed: tpe or random, or pip install torch)")


def make_sampler(spec: TuneSpec):
    import optuna                         # heavy: only when a study runs
    # The constraints reach the samplers through Trial.set_constraint (_tell).
    seed = spec.sweep.seed
    if spec.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    if spec.sampler == "gp":
        return optuna.samplers.GPSampler(seed=seed)
    startup = max(1, min(10, spec.trials // 3))
    return optuna.samplers.TPESampler(seed=seed, constant_liar=True,
                                      n_startup_trials=startup)


def distributions(spec: TuneSpec) -> dict:
    from optuna.distributions import (CategoricalDistribution, FloatDistribution,
                                      IntDistribution)
    out = {}
    for g in spec.gains:
        if g.kind == "choice":
            out[g.key] = CategoricalDistribution(list(g.values))
        elif g.kind == "int":
            out[g.key] = IntDistribution(*g.values)
        else:
            out[g.key] = FloatDistribution(*g.values, log=g.kind == "loguniform")
    return out


def open_study(plan: TunePlan):
    import optuna                         # heavy: only when a study runs
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    goal = plan.spec.objective.goal if plan.spec.objective.kind == "metric" else "maximize"
    return optuna.create_study(study_name=STUDY_NAME, storage=open_storage(plan.out),
                               sampler=make_sampler(plan.spec), direction=goal,
                               load_if_exists=True)


@dataclass
class _InFlight:
    trial: object                        # optuna.Trial
    waiting: set                         # sample ids without a row
    rows: dict = field(default_factory=dict)


class TrialLoop:
    """Asks, runs and tells trials until the study has ``spec.trials``."""

    def __init__(self, plan: TunePlan, study, client, writer, quiet: bool):
        self.plan, self.study, self.client, self.writer = plan, study, client, writer
        self.quiet = quiet
        self.by_id = {s.sample_id: s for s in plan.samples}
        self.token = token_of(repr(plan.spec.to_yaml()) + str(plan.out.resolve()))
        self.inflight: dict[int, _InFlight] = {}
        self.keys: dict[str, tuple[int, int]] = {}
        self.lost = 0

    def run(self, rows: dict, resumed: list, capacity: int) -> int:
        """Runs the study to its budget; returns the trials left unfinished
        (their futures lost by the cluster: --resume runs them)."""
        from distributed import as_completed
        self.pending = as_completed()
        for t in resumed:
            self._start(t, rows.get(t.number, {}))
        while self._asked() < self.plan.spec.trials and len(self.inflight) < capacity:
            self._ask()
        for fut, result, error in finished(self.pending, self.writer.maybe_flush):
            self._arrived(fut, result, error)
            while self._asked() < self.plan.spec.trials and len(self.inflight) < capacity:
                self._ask()
        return len(self.inflight)

    def _asked(self) -> int:
        return _asked_count(self.study)

    def _ask(self) -> None:
        trial = self.study.ask(distributions(self.plan.spec))
        self._start(trial, {})

    def _start(self, trial, done_rows: dict) -> None:
        try:
            configs = trial_configs(self.plan, trial.params)
        except ConfigError as e:
            trial.set_user_attr("message", f"ConfigError: {e}")
            self.study.tell(trial, state=_fail())
            self._say(trial.number, f"refused by the config: {e}")
            return
        run = _InFlight(trial, {s.sample_id for s in self.plan.samples} - set(done_rows),
                        dict(done_rows))
        self.inflight[trial.number] = run
        todo = [(s.sample_id, cfg) for s, cfg in zip(self.plan.samples, configs)
                if s.sample_id in run.waiting]
        if not todo:
            self._tell(run)
            return
        keys = [f"bh_tune-{self.token}-{trial.number}-{sid}" for sid, _ in todo]
        exp, ctrl = self.plan.spec.sweep.experiment, self.plan.spec.controller
        futures = self.client.map(run_task, [exp] * len(todo), [c for _, c in todo],
                                  [ctrl] * len(todo), key=keys, pure=False)
        for k, (sid, _) in zip(keys, todo):
            self.keys[k] = (trial.number, sid)
        for f in futures:
            self.pending.add(f)

    def _arrived(self, fut, result, error) -> None:
        number, sid = self.keys.pop(fut.key)
        run = self.inflight[number]
        if error is not None:
            result = _error_outcome(error)
            if result is None:               # lost by the cluster: no row, --resume reruns it
                self.lost += 1
                return
        row = {"trial": number, **make_row(self.plan.spec.sweep, self.by_id[sid],
                                           self.plan.spec.controller, result)}
        self.writer.add(row)
        run.rows[sid] = row
        run.waiting.discard(sid)
        if not run.waiting:
            self._tell(run)

    def _tell(self, run: _InFlight) -> None:
        # The rows reach the disk before the journal says COMPLETE.
        self.writer.flush()
        number = run.trial.number
        del self.inflight[number]
        rows = [run.rows[s.sample_id] for s in self.plan.samples]
        scores = trial_scores(self.plan.spec, rows)
        for c, v in zip(self.plan.spec.constraints, scores["constraints"]):
            run.trial.set_constraint(c.name, v)
        run.trial.set_user_attr("scores", {k: v for k, v in scores.items()
                                           if k != "constraints"})
        if math.isnan(scores["objective"]):
            run.trial.set_user_attr("message", f"no finite {self.plan.spec.objective.metric} "
                                    "in any sample")
            self.study.tell(run.trial, state=_fail())
            self._say(number, "failed: the objective's metric has no finite value")
            return
        self.study.tell(run.trial, scores["objective"])
        self._say(number, f"{self.plan.spec.objective.label} {scores['objective']:.4g}, "
                  f"{scores['n_success']}/{scores['n_samples']} succeed"
                  + ("" if scores["feasible"] else ", infeasible"))

    def _say(self, number: int, text: str) -> None:
        if not self.quiet:
            print(f"trial {number} (of 0-{self.plan.spec.trials - 1}): {text}", file=sys.stderr,
                  flush=True)


def _asked_count(study) -> int:
    """Trials asked so far: told (complete or failed) or running."""
    from optuna.trial import TrialState
    states = (TrialState.COMPLETE, TrialState.FAIL, TrialState.RUNNING)
    return len(study.get_trials(deepcopy=False, states=states))


def _fail():
    from optuna.trial import TrialState
    return TrialState.FAIL


def _error_outcome(error) -> dict | None:
    """A KilledWorker's crashed row; None for a future the cluster lost."""
    from distributed import KilledWorker      # heavy: only once a study has run
    if isinstance(error, KilledWorker):
        return crashed_outcome(error.allowed_failures, versions())
    return None


def _running_trials(study) -> list:
    import optuna                         # heavy: only when a study runs
    from optuna.trial import TrialState
    frozen = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    return [optuna.trial.Trial(study, t._trial_id) for t in frozen]


def _in_range(g, v) -> bool:
    return v in g.values if g.kind == "choice" else g.values[0] <= v <= g.values[1]


def _enqueue_defaults(plan: TunePlan, study) -> None:
    """The study's first trial is the preset's own gains when every one lies in
    its range: the search starts from the hand-tuned point and can only improve
    on it (on the tuning draws)."""
    gains = default_gains(plan.spec)
    if all(_in_range(g, gains[g.key]) for g in plan.spec.gains):
        study.enqueue_trial(gains)


def _capacity(client, workers: int | None) -> int:
    n = len(client.scheduler_info().get("workers", {})) or workers or 1
    return max(1, n)


def run_tune(spec, out, options: TuneOptions = TuneOptions()) -> dict:
    """Runs (or resumes) the study ``spec`` into ``out``, then its report and
    held-out sweeps. SpecError before anything runs if anything is wrong.
    Returns the summary (DIR/summary.json)."""
    o = options
    plan = plan_tune(spec, out, o)
    plan.out.mkdir(parents=True, exist_ok=True)
    dump_spec(plan.spec, plan.out / SPEC_FILE)
    study = open_study(plan)
    if not study.trials:
        _enqueue_defaults(plan, study)
    rows = read_rows(plan.out)
    resumed = _running_trials(study)
    writer = PartWriter(plan.out, row_schema(plan.spec), 10 ** 9, o.flush_s)
    if not o.quiet:
        print(f"tune {plan.spec.controller} on {plan.spec.sweep.experiment}: "
              f"{plan.spec.trials} trials x {len(plan.samples)} samples, "
              f"{_asked_count(study) - len(resumed)} done, {len(resumed)} resumed",
              file=sys.stderr, flush=True)
    try:
        with open_client(o.workers, o.scheduler, quiet=o.quiet) as client:
            loop = TrialLoop(plan, study, client, writer, o.quiet)
            unfinished = loop.run(rows, resumed, _capacity(client, o.workers))
    finally:
        writer.flush()
    summary = build_tune_report(plan.out)
    if unfinished:
        summary["unfinished_trials"] = unfinished
        return summary
    if o.heldout and plan.spec.heldout is not None and summary.get("best"):
        run_heldout(plan, o, tuned=not is_default(summary))
        summary = build_tune_report(plan.out)
    return summary


def _snapshot_best(out: Path) -> str:
    """DIR/heldout/tuned/best.yaml, a copy of the best.yaml its rows are of
    (the path its sweep's spec names). A study that went on since has another
    best: the held-out rows of the old one are removed, not resumed."""
    text = (out / BEST).read_text()
    where = out / HELDOUT / "tuned"
    snapshot = where / BEST
    if where.exists() and (not snapshot.is_file() or snapshot.read_text() != text):
        shutil.rmtree(where)
    where.mkdir(parents=True, exist_ok=True)
    snapshot.write_text(text)
    return str(snapshot.resolve())


def run_heldout(plan: TunePlan, o: TuneOptions, tuned: bool = True) -> None:
    """The default and the tuned gains on fresh draws (tune.heldout's seed and
    samples): two sweeps, DIR/heldout/default and DIR/heldout/tuned; only the
    first when the best gains are the preset's (``tuned`` False)."""
    h = plan.spec.heldout
    sweep = replace(plan.spec.sweep, seed=h.seed, samples=h.samples)
    runs = [("default", sweep.config)] + ([("tuned", _snapshot_best(plan.out))] if tuned else [])
    for name, config in runs:
        where = plan.out / HELDOUT / name
        run_sweep(replace(sweep, config=config), where,
                  SweepOptions(workers=o.workers, scheduler=o.scheduler,
                               resume=where.exists(), quiet=o.quiet))

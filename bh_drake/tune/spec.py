"""The tune spec: a sweep spec (the uncertainty to be robust to) plus one
``tune`` block (the controller, its gains' search ranges, the objective, the
constraints, the budget), checked, as a typed value.

    experiment: joints                  # the sweep spec's keys (bh_drake.sweep.spec),
    samples: 16                         # but no controllers: tune.controller is the one
    seed: 1
    parameters: {uncertainty.mass_scale: {uniform: [0.5, 2.0]}}
    success: {final_error_rad: {max: 1.0e-3}}
    tune:
      controller: smc                   # a registry name or package.module:factory
      gains:                            # dotted config key -> one search range
        joint_hosm.alpha: {loguniform: [10, 1.0e+5]}
        joint_hosm.lam: {uniform: [2, 60]}
      objective: success_lower_bound    # or {metric: M, stat: S, goal: minimize|maximize}
      constraints:                      # metric -> {stat: {max|min: value}}
        torque_tv: {p95: {max: 1000}}
      trials: 60
      sampler: tpe                      # tpe | gp | random
      heldout: {seed: 2, samples: 100}  # optional: the default and best.yaml on fresh draws

Every problem raises ``SpecError`` (one line: the spec's key, the value, what
is allowed). ``check_tune_config`` checks the gain keys against the config.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..config import Config, ConfigError
from ..experiments.table import EXPERIMENTS
from ..registry import entry
from ..sweep.spec import Spec, SpecError, parse_spec

GAIN_KINDS = ("uniform", "loguniform", "int", "choice")
STATS = ("mean", "median", "p95", "cvar90")
GOALS = ("minimize", "maximize")
SAMPLERS = ("tpe", "gp", "random")
RATE_OBJECTIVES = ("success_lower_bound", "success_rate")
TUNE_KEYS = ("controller", "gains", "objective", "constraints", "trials", "sampler",
             "heldout")


@dataclass(frozen=True)
class Gain:
    """One searched config key: (low, high) for uniform, loguniform and int,
    the listed values for choice."""
    key: str
    kind: str
    values: tuple

    def to_yaml(self) -> dict:
        return {self.kind: list(self.values)}


@dataclass(frozen=True)
class Objective:
    """``success_lower_bound`` / ``success_rate`` (maximized), or a statistic
    of one metric over a trial's samples."""
    kind: str                          # one of RATE_OBJECTIVES, or "metric"
    metric: str | None = None
    stat: str | None = None
    goal: str = "maximize"

    @property
    def label(self) -> str:
        return self.kind if self.kind != "metric" else f"{self.stat} {self.metric}"

    def to_yaml(self):
        if self.kind != "metric":
            return self.kind
        return {"metric": self.metric, "stat": self.stat, "goal": self.goal}


@dataclass(frozen=True)
class Constraint:
    """``stat`` of ``metric`` over a trial's samples kept at most (``max``)
    or at least (``min``) ``value``."""
    metric: str
    stat: str
    bound: str                         # max | min
    value: float

    @property
    def name(self) -> str:
        return f"{self.metric}:{self.stat}"


@dataclass(frozen=True)
class HeldOut:
    seed: int
    samples: int


@dataclass(frozen=True)
class TuneSpec:
    sweep: Spec                        # its controllers: (controller,)
    controller: str
    gains: tuple[Gain, ...]
    objective: Objective
    constraints: tuple[Constraint, ...]
    trials: int
    sampler: str
    heldout: HeldOut | None = None

    @property
    def gain_keys(self) -> list[str]:
        return [g.key for g in self.gains]

    def with_trials(self, trials: int | None) -> "TuneSpec":
        return self if trials is None else replace(self, trials=_positive_int(
            "--trials", trials))

    def to_yaml(self) -> dict:
        doc = self.sweep.to_yaml()
        del doc["controllers"]
        tune = {"controller": self.controller,
                "gains": {g.key: g.to_yaml() for g in self.gains},
                "objective": self.objective.to_yaml(),
                "constraints": {c.metric: {c.stat: {c.bound: c.value}}
                                for c in self.constraints},
                "trials": self.trials, "sampler": self.sampler}
        if self.heldout is not None:
            tune["heldout"] = {"seed": self.heldout.seed, "samples": self.heldout.samples}
        doc["tune"] = tune
        return doc


def parse_tune_spec(data, source: str = "spec") -> TuneSpec:
    """A TuneSpec from plain data (a YAML document), every field checked."""
    if not isinstance(data, dict) or not isinstance(data.get("tune"), dict):
        raise SpecError(f"{source}: tune: missing (allowed: a sweep spec with a tune "
                        f"block of {', '.join(TUNE_KEYS)})")
    block = data["tune"]
    if "controllers" in data:
        raise SpecError(f"{source}: controllers: {data['controllers']!r} (allowed: none "
                        "in a tune spec; tune.controller names the one tuned)")
    try:
        return _parse(data, block, source)
    except SpecError as e:
        raise SpecError(f"{source}: {e}") from None


def _parse(data: dict, block: dict, source: str) -> TuneSpec:
    unknown = [k for k in block if k not in TUNE_KEYS]
    if unknown:
        raise SpecError(f"tune: unknown key {unknown[0]!r} (allowed: {', '.join(TUNE_KEYS)})")
    controller = block.get("controller")
    if not isinstance(controller, str) or not controller:
        raise SpecError(f"tune controller: {controller!r} (allowed: a registry name or "
                        "package.module:factory)")
    sweep_doc = {k: v for k, v in data.items() if k != "tune"}
    sweep_doc["controllers"] = [controller]
    try:
        sweep = parse_spec(sweep_doc, "")
    except SpecError as e:
        raise SpecError(str(e).removeprefix(": ").replace("controllers:", "tune controller:",
                                                          1)) from None
    gains = _gains(sweep, block.get("gains"))
    metrics = EXPERIMENTS[sweep.experiment].metrics
    return TuneSpec(sweep, controller, gains,
                    _objective(block.get("objective", "success_lower_bound"), metrics),
                    _constraints(block.get("constraints") or {}, metrics),
                    _positive_int("tune trials", block.get("trials", 20)),
                    _sampler(block.get("sampler", "tpe")), _heldout(block.get("heldout")))


def _positive_int(where: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise SpecError(f"{where}: {value!r} (allowed: an integer >= 1)")
    return value


def _number(where: str, value) -> float:
    """A finite number; YAML 1.1 reads ``1e5`` as a string, so numeric strings count."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        raise SpecError(f"{where}: {value!r} (allowed: a finite number)")
    return value


def _gains(sweep: Spec, value) -> tuple[Gain, ...]:
    if not isinstance(value, dict) or not value:
        raise SpecError(f"tune gains: {value!r} (allowed: a non-empty mapping dotted.key "
                        f"-> {{{'|'.join(GAIN_KINDS)}: ...}})")
    taken = set(sweep.base) | set(sweep.parameter_keys)
    gains = []
    for key, rng in value.items():
        where = f"tune gains {key}"
        if not isinstance(key, str) or not key or "=" in key:
            raise SpecError(f"tune gains: key {key!r} (allowed: a dotted config key)")
        if key in taken:
            raise SpecError(f"{where}: also in base or parameters (allowed: a key tuned "
                            "or drawn, not both)")
        gains.append(_gain(where, key, rng))
    return tuple(gains)


def _gain(where: str, key: str, rng) -> Gain:
    if not isinstance(rng, dict) or len(rng) != 1 or next(iter(rng)) not in GAIN_KINDS:
        raise SpecError(f"{where}: {rng!r} (allowed: one of {{{', '.join(GAIN_KINDS)}: "
                        "...}})")
    kind, values = next(iter(rng.items()))
    if kind == "choice":
        if not isinstance(values, list) or not values or len(set(map(repr, values))) \
                != len(values):
            raise SpecError(f"{where} choice: {values!r} (allowed: a non-empty list, each "
                            "value once)")
        return Gain(key, kind, tuple(values))
    if not isinstance(values, list) or len(values) != 2:
        raise SpecError(f"{where} {kind}: {values!r} (allowed: [low, high] with low < high)")
    lo, hi = (_number(f"{where} {kind}", v) for v in values)
    if kind == "int" and not all(float(v).is_integer() for v in (lo, hi)):
        raise SpecError(f"{where} int: {values!r} (allowed: [low, high], integers)")
    if not lo < hi:
        raise SpecError(f"{where} {kind}: {values!r} is an empty range (allowed: low < high)")
    if kind == "loguniform" and lo <= 0:
        raise SpecError(f"{where} loguniform: {values!r} (allowed: 0 < low < high)")
    cast = int if kind == "int" else float
    return Gain(key, kind, (cast(lo), cast(hi)))


def _objective(value, metrics) -> Objective:
    if isinstance(value, str):
        if value not in RATE_OBJECTIVES:
            raise SpecError(f"tune objective: {value!r} (allowed: {', '.join(RATE_OBJECTIVES)}"
                            " or {metric: NAME, stat: STAT, goal: minimize|maximize})")
        return Objective(value)
    if not isinstance(value, dict) or set(value) - {"metric", "stat", "goal"} or \
            "metric" not in value:
        raise SpecError(f"tune objective: {value!r} (allowed: {', '.join(RATE_OBJECTIVES)} "
                        "or {metric: NAME, stat: STAT, goal: minimize|maximize})")
    metric, stat = value["metric"], value.get("stat", "mean")
    goal = value.get("goal", "minimize")
    if metric not in metrics:
        raise SpecError(f"tune objective metric: {metric!r} is not a metric of this "
                        f"experiment (allowed: {', '.join(metrics)})")
    if stat not in STATS:
        raise SpecError(f"tune objective stat: {stat!r} (allowed: {', '.join(STATS)})")
    if goal not in GOALS:
        raise SpecError(f"tune objective goal: {goal!r} (allowed: {', '.join(GOALS)})")
    return Objective("metric", metric, stat, goal)


def _constraints(value, metrics) -> tuple[Constraint, ...]:
    if not isinstance(value, dict):
        raise SpecError(f"tune constraints: {value!r} (allowed: a mapping metric -> "
                        "{stat: {max|min: value}})")
    out = []
    for metric, by_stat in value.items():
        where = f"tune constraints {metric}"
        if metric not in metrics:
            raise SpecError(f"tune constraints: unknown metric {metric!r} (allowed: "
                            f"{', '.join(metrics)})")
        if not isinstance(by_stat, dict) or not by_stat:
            raise SpecError(f"{where}: {by_stat!r} (allowed: {{stat: {{max|min: value}}}}, "
                            f"stat one of {', '.join(STATS)})")
        for stat, bound in by_stat.items():
            if stat not in STATS:
                raise SpecError(f"{where}: unknown statistic {stat!r} (allowed: "
                                f"{', '.join(STATS)})")
            if not isinstance(bound, dict) or len(bound) != 1 or \
                    next(iter(bound)) not in ("max", "min"):
                raise SpecError(f"{where} {stat}: {bound!r} (allowed: {{max: value}} or "
                                "{min: value})")
            (kind, v), = bound.items()
            out.append(Constraint(metric, stat, kind, float(_number(f"{where} {stat} "
                                                                    f"{kind}", v))))
    return tuple(out)


def _sampler(value) -> str:
    if value not in SAMPLERS:
        raise SpecError(f"tune sampler: {value!r} (allowed: {', '.join(SAMPLERS)})")
    return value


def _heldout(value) -> HeldOut | None:
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) != {"seed", "samples"}:
        raise SpecError(f"tune heldout: {value!r} (allowed: {{seed: S, samples: N}})")
    seed = value["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SpecError(f"tune heldout seed: {seed!r} (allowed: an integer >= 0)")
    return HeldOut(seed, _positive_int("tune heldout samples", value["samples"]))


def check_tune_config(spec: TuneSpec, source: str) -> None:
    """Every gain key is a numeric field of the config (or, for choice, any
    field): SpecError naming it otherwise. A value the config refuses is a
    trial's failure, not the spec's."""
    for g in spec.gains:
        node = Config()
        for part in g.key.split("."):
            if not hasattr(node, part) or part.startswith("_"):
                raise SpecError(f"{source}: tune gains {g.key}: unknown config key "
                                "(allowed: a dotted key of bh_drake.config.Config, "
                                "docs/config.md)")
            node = getattr(node, part)
        numeric = isinstance(node, (int, float)) and not isinstance(node, bool)
        if g.kind != "choice" and not numeric:
            raise SpecError(f"{source}: tune gains {g.key}: {type(node).__name__} "
                            f"(allowed: {g.kind} on a numeric key; choice for others)")
    try:
        entry(EXPERIMENTS[spec.sweep.experiment].space, spec.controller)
    except ConfigError as e:
        raise SpecError(f"{source}: tune controller: {spec.controller!r} (allowed: "
                        f"{e.allowed})") from None

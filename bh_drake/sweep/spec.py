"""The sweep spec (YAML): its format, checked, as a typed value.

    experiment: grasp                        # joints | grasp | manipulate
    controllers: [afim, imc]                 # registry names or package.module:factory
    samples: 64                              # random draws per grid cell
    seed: 1
    base: {grasp.hold_time: 2.0}             # dotted key -> value, every sample
    parameters:                              # dotted key -> one distribution
      object.mass: {uniform: [0.05, 0.3]}
      object.hydroelastic_modulus: {loguniform: [1.0e+5, 1.0e+7]}
      object.shape: {choice: [box, sphere, cylinder]}
      uncertainty.mass_scale: {normal: [1.0, 0.2], clip: [0.5, 2.0]}
      disturbance.frequency: {grid: [0.5, 2, 5]}     # or {grid: {geomspace: [a, b, n]}}
    success: {force_ss_error_n: {max: 0.2}, object_dropped: {equals: false}}

Every problem raises ``SpecError`` with one line naming the spec's key and
what is allowed. Whether a key exists in the config, and whether the config
accepts a value, is checked by ``sampling`` (it needs the config).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..config import ConfigError
from ..experiments.table import EXPERIMENTS
from ..registry import entry
from ..resources import preset_names

KINDS = ("uniform", "loguniform", "normal", "choice", "grid")
TOP_KEYS = ("experiment", "controllers", "samples", "seed", "config", "base", "parameters",
            "success")
BOUNDS = ("max", "min", "equals")
GRID_RANGES = ("geomspace", "linspace")
GRID_DIGITS = 12


class SpecError(ValueError):
    """A bad sweep spec; its text is one line: where (the spec's keys) and what is allowed."""


@dataclass(frozen=True)
class Parameter:
    """One sampled config key. ``values``: (low, high) for uniform and
    loguniform, (mean, std) for normal, the listed values for choice and grid;
    ``clip``: (low, high) a normal draw is clipped to, or None."""
    key: str
    kind: str
    values: tuple
    clip: tuple | None = None

    def draw(self, rng) -> Any:
        """One value from ``rng`` (a numpy Generator); grid parameters are not drawn."""
        if self.kind == "uniform":
            return float(rng.uniform(*self.values))
        if self.kind == "loguniform":
            lo, hi = self.values
            return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        if self.kind == "normal":
            v = float(rng.normal(*self.values))
            return v if self.clip is None else min(max(v, self.clip[0]), self.clip[1])
        if self.kind == "choice":
            return self.values[int(rng.integers(len(self.values)))]
        raise ValueError(f"{self.key}: a grid parameter is crossed, not drawn")

    def to_yaml(self) -> dict:
        doc = {self.kind: list(self.values)}
        if self.clip is not None:
            doc["clip"] = list(self.clip)
        return doc


@dataclass(frozen=True)
class Spec:
    experiment: str
    controllers: tuple[str, ...]
    samples: int                       # random draws per grid cell
    seed: int
    base: dict                         # dotted key -> value
    parameters: tuple[Parameter, ...]
    success: dict                      # metric -> {max|min|equals: value}
    config: str | None = None          # the preset under base (None: the defaults)

    @property
    def grid(self) -> tuple[Parameter, ...]:
        return tuple(p for p in self.parameters if p.kind == "grid")

    @property
    def parameter_keys(self) -> list[str]:
        return [p.key for p in self.parameters]

    def with_samples(self, samples: int | None) -> "Spec":
        if samples is None:
            return self
        _positive_int("--samples", samples)
        return replace(self, samples=samples)

    def with_config(self, config: str | None) -> "Spec":
        """The spec on the preset ``config`` (None: unchanged)."""
        return self if config is None else replace(self, config=_config(config))

    def to_yaml(self) -> dict:
        """Plain data that ``parse_spec`` reads back into an equal Spec."""
        doc = {"experiment": self.experiment, "controllers": list(self.controllers),
               "samples": self.samples, "seed": self.seed}
        if self.config is not None:
            doc["config"] = self.config
        doc.update({"base": dict(self.base),
                    "parameters": {p.key: p.to_yaml() for p in self.parameters},
                    "success": {m: dict(b) for m, b in self.success.items()}})
        return doc


def read_spec_yaml(path):
    """A spec file's YAML document (SpecError if it is missing or not YAML)."""
    import yaml                           # PyYAML's line numbers; only for specs
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise SpecError(f"{path}: cannot read the spec ({e.strerror})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as e:
        where = getattr(e, "problem_mark", None)
        at = f" at line {where.line + 1}" if where is not None else ""
        raise SpecError(f"{path}: not valid YAML{at}") from None


def load_spec(path) -> Spec:
    """The checked Spec of a YAML file (SpecError if it is missing or bad)."""
    return parse_spec(read_spec_yaml(path), str(path))


def dump_spec(spec, path) -> None:
    """Writes ``spec`` (a Spec, or any spec with ``to_yaml()``: a tune's) as
    YAML (the spec as run), atomically."""
    import yaml                           # PyYAML's line numbers; only for specs
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(yaml.safe_dump(spec.to_yaml(), sort_keys=False))
    tmp.replace(path)


def parse_spec(data, source: str = "spec") -> Spec:
    """A Spec from plain data (a YAML document), every field checked."""
    try:
        return _parse(data)
    except SpecError as e:
        raise SpecError(f"{source}: {e}") from None


def _parse(data) -> Spec:
    if not isinstance(data, dict):
        raise SpecError(f"a mapping with keys {', '.join(TOP_KEYS)}")
    unknown = [k for k in data if k not in TOP_KEYS]
    if unknown:
        raise SpecError(f"unknown key {unknown[0]!r} (allowed: {', '.join(TOP_KEYS)})")
    for key in ("experiment", "controllers"):
        if key not in data:
            raise SpecError(f"{key}: missing (required: experiment, controllers)")
    experiment = _experiment(data["experiment"])
    controllers = _controllers(experiment, data["controllers"])
    samples = _positive_int("samples", data.get("samples", 1))
    seed = _seed(data.get("seed", 0))
    parameters = _parameters(experiment, data.get("parameters") or {})
    base = _base(experiment, data.get("base") or {}, [p.key for p in parameters])
    success = _success(experiment, data.get("success") or {})
    config = _config(data["config"]) if data.get("config") is not None else None
    return Spec(experiment, controllers, samples, seed, base, parameters, success, config)


def _config(value) -> str:
    """A preset name or a YAML file (a tuned ``best.yaml``): the layer under
    ``base`` of every sample's config. A file is kept as its absolute path, so
    the spec as run names it from anywhere."""
    if isinstance(value, str) and value in preset_names():
        return value
    if isinstance(value, str) and value.endswith((".yaml", ".yml")) and Path(value).is_file():
        return str(Path(value).resolve())
    raise SpecError(f"config: {value!r} (allowed: one of the presets {preset_names()} or "
                    "an existing YAML file)")


def _experiment(value) -> str:
    if value not in EXPERIMENTS:
        raise SpecError(f"experiment: {value!r} (allowed: {', '.join(EXPERIMENTS)})")
    return value


def _controllers(experiment: str, value) -> tuple[str, ...]:
    if not isinstance(value, list) or not value or \
            not all(isinstance(v, str) and v for v in value):
        raise SpecError(f"controllers: {value!r} (allowed: a non-empty list of registry "
                        "names or package.module:factory paths)")
    if len(set(value)) != len(value):
        raise SpecError(f"controllers: {value!r} (allowed: each name once)")
    for name in value:
        try:
            entry(EXPERIMENTS[experiment].space, name)
        except ConfigError as e:
            raise SpecError(f"controllers: {name!r} is not a {experiment} controller "
                            f"(allowed: {e.allowed})") from None
    return tuple(value)


def _positive_int(where: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise SpecError(f"{where}: {value!r} (allowed: an integer >= 1)")
    return value


def _seed(value) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise SpecError(f"seed: {value!r} (allowed: an integer >= 0)")
    return value


def _number(where: str, value, finite: bool = True) -> float:
    """A number; YAML 1.1 reads ``1e5`` as a string, so numeric strings count."""
    if isinstance(value, bool):
        raise SpecError(f"{where}: {value!r} (allowed: a number)")
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            raise SpecError(f"{where}: {value!r} (allowed: a number)") from None
    if not isinstance(value, (int, float)) or (finite and not math.isfinite(value)):
        raise SpecError(f"{where}: {value!r} (allowed: a finite number)")
    return float(value) if isinstance(value, float) else value


def _pair(where: str, value, what: str) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise SpecError(f"{where}: {value!r} (allowed: {what})")
    return tuple(float(_number(where, v)) for v in value)


def _controllers_key_guard(experiment: str, where: str, key: str) -> None:
    if key == EXPERIMENTS[experiment].controllers_key:
        raise SpecError(f"{where}: {key} (allowed: any config key but the controller "
                        "list, which is the spec's controllers)")


def _base(experiment: str, value, parameter_keys: list[str]) -> dict:
    if not isinstance(value, dict):
        raise SpecError(f"base: {value!r} (allowed: a mapping dotted.key -> value)")
    for key, v in value.items():
        where = f"base {key}"
        if not isinstance(key, str) or not key or "=" in key:
            raise SpecError(f"base: key {key!r} (allowed: a dotted config key)")
        _controllers_key_guard(experiment, where, key)
        if key in parameter_keys:
            raise SpecError(f"{where}: also a parameter (allowed: a key in base or in "
                            "parameters, not both)")
        if v is None or isinstance(v, dict) or \
                (isinstance(v, list) and not all(_is_scalar(x) for x in v)):
            raise SpecError(f"{where}: {v!r} (allowed: a number, string, true/false or "
                            "a list of them)")
    return dict(value)


def _is_scalar(v) -> bool:
    return isinstance(v, (bool, int, float, str))


def _parameters(experiment: str, value) -> tuple[Parameter, ...]:
    if not isinstance(value, dict):
        raise SpecError(f"parameters: {value!r} (allowed: a mapping dotted.key -> "
                        "distribution)")
    params = []
    for key, dist in value.items():
        if not isinstance(key, str) or not key or "=" in key:
            raise SpecError(f"parameters: key {key!r} (allowed: a dotted config key)")
        _controllers_key_guard(experiment, f"parameters {key}", key)
        params.append(_parameter(key, dist))
    return tuple(params)


def _parameter(key: str, dist) -> Parameter:
    where = f"parameters {key}"
    if not isinstance(dist, dict):
        raise SpecError(f"{where}: {dist!r} (allowed: one of {{{', '.join(KINDS)}: ...}})")
    kinds = [k for k in dist if k in KINDS]
    extra = [k for k in dist if k not in KINDS and k != "clip"]
    if extra:
        raise SpecError(f"{where}: unknown distribution {extra[0]!r} "
                        f"(allowed: {', '.join(KINDS)}; clip with normal)")
    if len(kinds) != 1:
        raise SpecError(f"{where}: {dist!r} (allowed: exactly one of {', '.join(KINDS)})")
    kind = kinds[0]
    if "clip" in dist and kind != "normal":
        raise SpecError(f"{where}: clip with {kind} (allowed: clip with normal only)")
    if kind in ("choice", "grid"):
        return Parameter(key, kind, _listed(f"{where} {kind}", dist[kind], kind == "grid"))
    return _numeric(where, key, kind, dist)


def _numeric(where: str, key: str, kind: str, dist: dict) -> Parameter:
    if kind == "normal":
        mean, std = _pair(f"{where} normal", dist["normal"], "[mean, std] with std > 0")
        if std <= 0:
            raise SpecError(f"{where} normal: std {std!r} (allowed: std > 0)")
        clip = None
        if "clip" in dist:
            clip = _pair(f"{where} clip", dist["clip"], "[low, high] with low < high")
            if not clip[0] < clip[1]:
                raise SpecError(f"{where} clip: {list(clip)} (allowed: low < high)")
        return Parameter(key, kind, (mean, std), clip)
    lo, hi = _pair(f"{where} {kind}", dist[kind], "[low, high] with low < high")
    if not lo < hi:
        raise SpecError(f"{where} {kind}: [{lo!r}, {hi!r}] (allowed: low < high)")
    if kind == "loguniform" and lo <= 0:
        raise SpecError(f"{where} loguniform: low {lo!r} (allowed: 0 < low < high)")
    return Parameter(key, kind, (lo, hi))


def _listed(where: str, value, grid: bool) -> tuple:
    """The values of a choice or grid: one kind of scalar (numbers, names or
    true/false); a grid also takes {geomspace|linspace: [start, stop, num]}."""
    if grid and isinstance(value, dict):
        value = _grid_range(where, value)
    if not isinstance(value, list) or not value:
        raise SpecError(f"{where}: {value!r} (allowed: a non-empty list of values)")
    kinds = {_scalar_kind(v) for v in value}
    if None in kinds or len(kinds) != 1:
        raise SpecError(f"{where}: {value!r} (allowed: numbers, names or true/false, "
                        "one kind per list)")
    if kinds == {"number"}:
        value = [_number(where, v) for v in value]
        if any(isinstance(v, float) for v in value):
            value = [float(v) for v in value]
    if len(set(value)) != len(value):
        raise SpecError(f"{where}: {value!r} (allowed: each value once)")
    return tuple(value)


def _scalar_kind(v) -> str | None:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, (int, float)):
        return "number"
    if isinstance(v, str):
        try:
            float(v)
            return "number"
        except ValueError:
            return "name"
    return None


def _grid_range(where: str, value: dict) -> list[float]:
    if len(value) != 1 or next(iter(value)) not in GRID_RANGES:
        raise SpecError(f"{where}: {value!r} (allowed: a list, or one of "
                        f"{', '.join(GRID_RANGES)}: [start, stop, num])")
    name, args = next(iter(value.items()))
    if not isinstance(args, list) or len(args) != 3 or isinstance(args[2], bool) or \
            not isinstance(args[2], int) or args[2] < 1:
        raise SpecError(f"{where} {name}: {args!r} (allowed: [start, stop, num], num an "
                        "integer >= 1)")
    start, stop = (float(_number(f"{where} {name}", a)) for a in args[:2])
    if name == "geomspace" and (start <= 0 or stop <= 0):
        raise SpecError(f"{where} geomspace: {args!r} (allowed: start, stop > 0)")
    # Rounded to GRID_DIGITS significant digits: numpy's vectorised log and exp
    # differ by an ulp between CPUs (its SIMD dispatch), and a grid must be the
    # same numbers on every host (a chattering law's row moves with that ulp).
    return [float(f"{v:.{GRID_DIGITS}g}") for v in getattr(np, name)(start, stop, args[2])]


def _success(experiment: str, value) -> dict:
    if not isinstance(value, dict):
        raise SpecError(f"success: {value!r} (allowed: a mapping metric -> bound)")
    names = EXPERIMENTS[experiment].metrics
    out = {}
    for metric, bound in value.items():
        where = f"success {metric}"
        if metric not in names:
            raise SpecError(f"success: unknown metric {metric!r} of {experiment} "
                            f"(allowed: {', '.join(names)})")
        if not isinstance(bound, dict) or not bound or \
                any(k not in BOUNDS for k in bound):
            raise SpecError(f"{where}: {bound!r} (allowed: a mapping with "
                            f"{', '.join(BOUNDS)})")
        out[metric] = {k: (_number(f"{where} {k}", v, finite=False) if k != "equals"
                           else _equals(where, v)) for k, v in bound.items()}
    return out


def _equals(where: str, v):
    if not _is_scalar(v):
        raise SpecError(f"{where} equals: {v!r} (allowed: a number, name or true/false)")
    return v


def success_of(spec: Spec, metrics: dict) -> bool:
    """Whether every bound of ``spec.success`` holds for ``metrics`` (a missing
    or NaN value fails its bound). No bounds: True."""
    for metric, bound in spec.success.items():
        v = metrics.get(metric)
        if v is None or (isinstance(v, float) and math.isnan(v)):
            return False
        if "max" in bound and not v <= bound["max"]:
            return False
        if "min" in bound and not v >= bound["min"]:
            return False
        if "equals" in bound and not v == bound["equals"]:
            return False
    return True

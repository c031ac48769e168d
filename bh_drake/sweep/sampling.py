"""A spec's samples: the grid crossed, random draws seeded per sample, and
each sample's config built and checked by ``bh_drake.load.load_config``.

Sample ids run draw-major over the grid cells: sample ``i`` is grid cell
``i % n_cells`` and random draw ``i // n_cells``; its random parameters come,
in the spec's order, from ``numpy.random.default_rng(SeedSequence(seed,
spawn_key=(i,)))``. A sample therefore depends only on (spec, i): not on the
worker, the order of execution, nor on ``samples`` (a larger sweep extends a
smaller one).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..config import ConfigError, to_dict
from ..load import load_config
from ..experiments.table import EXPERIMENTS
from .spec import Spec, SpecError


@dataclass(frozen=True)
class Sample:
    sample_id: int
    params: dict               # dotted config key -> value, in the spec's order


def grid_cells(spec: Spec) -> list[dict]:
    """The grid parameters crossed (the first varies slowest); [{}] without a grid."""
    grid = spec.grid
    return [dict(zip((p.key for p in grid), values))
            for values in itertools.product(*(p.values for p in grid))]


def n_samples(spec: Spec) -> int:
    return spec.samples * len(grid_cells(spec))


def draw_sample(spec: Spec, sample_id: int, cells: list[dict] | None = None) -> Sample:
    """Sample ``sample_id``: its grid cell and its random draws."""
    cells = grid_cells(spec) if cells is None else cells
    cell = cells[sample_id % len(cells)]
    rng = np.random.default_rng(np.random.SeedSequence(spec.seed, spawn_key=(sample_id,)))
    params = {p.key: cell[p.key] if p.kind == "grid" else p.draw(rng)
              for p in spec.parameters}
    return Sample(sample_id, params)


def draw_samples(spec: Spec) -> list[Sample]:
    cells = grid_cells(spec)
    return [draw_sample(spec, i, cells) for i in range(spec.samples * len(cells))]


def format_value(value) -> str:
    """A value as the YAML text of a ``--set`` override (floats exact: repr)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, list):
        return "[" + ", ".join(format_value(v) for v in value) + "]"
    return str(value)


def _items(values: dict) -> list[str]:
    return [f"{k}={format_value(v)}" for k, v in values.items()]


def base_overrides(spec: Spec) -> list[str]:
    return _items(spec.base)


def sample_overrides(spec: Spec, sample: Sample) -> list[str]:
    """The ``dotted.key=value`` overrides of one sample: base, then its parameters."""
    return base_overrides(spec) + _items(sample.params)


def sample_config(spec: Spec, sample: Sample):
    """The checked Config of one sample (ConfigError if the config refuses it)."""
    return load_config(spec.config, sample_overrides(spec, sample))


def config_value(cfg, key: str):
    node = cfg
    for part in key.split("."):
        node = getattr(node, part)
    return node


def _describe(sample: Sample, limit: int = 4) -> str:
    items = [f"{k}={format_value(v)}" for k, v in sample.params.items()]
    more = f", ... {len(items) - limit} more" if len(items) > limit else ""
    return ", ".join(items[:limit]) + more


def _names(e, keys) -> bool:
    """Whether ConfigError ``e`` is about one of ``keys`` (``object.size[0]`` is
    about object.size), not about another key a combination made invalid."""
    return any(e.key == k or e.key.startswith(k + "[") for k in keys)


def check_spec_config(spec: Spec, source: str) -> None:
    """The base and every listed value (or bound) of each parameter, each
    loaded into the config: SpecError naming the spec's key for an unknown
    key or a value the config refuses. A value valid only in combination
    with other parameters is left to the per-sample check."""
    base = base_overrides(spec)
    try:
        load_config(spec.config, base)
    except ConfigError as e:
        if _names(e, spec.base):
            raise SpecError(f"{source}: base {e.key}: {e}") from None
    for p in spec.parameters:
        for value in _probe_values(p):
            try:
                load_config(spec.config, base + [f"{p.key}={format_value(value)}"])
            except ConfigError as e:
                if _names(e, [p.key]):
                    raise SpecError(f"{source}: parameters {p.key}: {e}") from None


def check_controllers(spec: Spec, sample: Sample, source: str) -> None:
    """The spec's controllers in ``sample``'s config (a dotted path is
    imported and its system's ports checked): SpecError if refused."""
    names = ", ".join(spec.controllers)
    try:
        load_config(spec.config, sample_overrides(spec, sample)
                    + [f"{EXPERIMENTS[spec.experiment].controllers_key}=[{names}]"])
    except ConfigError as e:
        raise SpecError(f"{source}: controllers: {e}") from None


def _probe_values(p) -> tuple:
    if p.kind in ("choice", "grid"):
        return p.values
    if p.kind == "normal":
        return (p.values[0],) + (tuple(p.clip) if p.clip else ())
    return p.values


def sample_configs(spec: Spec, samples: list[Sample], source: str) -> list[dict]:
    """Every sample's config as plain data (``to_dict``), each checked; a
    refused one raises SpecError naming the sample and the config's key."""
    out = []
    for s in samples:
        try:
            cfg = sample_config(spec, s)
        except ConfigError as e:
            raise SpecError(f"{source}: sample {s.sample_id} ({_describe(s)}): {e}") from None
        for key, value in s.params.items():
            got = config_value(cfg, key)
            if not _same(got, value):
                raise SpecError(f"{source}: sample {s.sample_id}: {key}={format_value(value)}"
                                f" was read into the config as {got!r}")
        out.append(to_dict(cfg))
    return out


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, (int, float)) and not isinstance(b, bool):
        return a == b or (math.isnan(a) and math.isnan(b))
    return a == b

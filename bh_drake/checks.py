"""The range checks every config check is made of: ConfigError naming
the key, the value and what is allowed (used by bh_drake.validation and by
each hand's own check_config)."""
from __future__ import annotations

import math
from pathlib import Path

from .config import ConfigError


def positive(key: str, v: float, allow_zero: bool = False) -> None:
    ok = math.isfinite(v) and (v >= 0 if allow_zero else v > 0)
    if not ok:
        raise ConfigError(key, v, "a finite number >= 0" if allow_zero else "a finite number > 0")


def choice(key: str, v: str, allowed) -> None:
    if v not in allowed:
        raise ConfigError(key, v, "one of " + ", ".join(allowed))


def check_out(out: Path) -> None:
    """ConfigError (--out) if the output folder cannot be one: it, or a folder
    above it, is an existing file. Checked before anything is loaded or
    simulated, not when the first output is written."""
    for path in (out, *out.parents):
        if path.exists() and not path.is_dir():
            what = "is" if path == out else f"is inside {path}, which is"
            raise ConfigError("--out", str(out), f"a folder, new or existing (this {what} "
                              "a file)")

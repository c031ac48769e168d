"""The checked config: ``load_config`` reads a config (bh_drake.config) and
checks it (bh_drake.validation) before anything is built or simulated."""
from __future__ import annotations

from .config import Config, read_config
from .hand_interface.table import import_hands
from .validation import validate


def load_config(config: str | None = None, overrides: list[str] = (),
                check: bool = True, base: Config | None = None) -> Config:
    """Defaults (or ``base``), then the YAML file or preset ``config``, then
    ``key=value`` overrides; then the range checks of bh_drake.validation
    (``check=False`` skips them). ConfigError names the first bad key."""
    import_hands()
    cfg = read_config(config, overrides, base)
    if check:
        validate(cfg)
    return cfg

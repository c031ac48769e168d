"""Package data: the hand model and the presets, read with ``importlib.resources``.

In the repository they live at the top level (``models/``, ``configs/``);
pyproject.toml maps those folders into the package as ``bh_drake.models`` and
``bh_drake.configs``, so an installed wheel carries them and nothing is looked
up relative to a source checkout.
"""
from __future__ import annotations

from importlib.resources import files

MODELS = "bh_drake.models"
CONFIGS = "bh_drake.configs"
SWEEP_SPECS = "bh_drake.sweeps"


def model_text(name: str) -> str:
    """The text of a model file of ``bh_drake.models``."""
    return files(MODELS).joinpath(name).read_text()


def preset_names() -> list[str]:
    """Names of the shipped presets (``configs/NAME.yaml``), sorted."""
    return sorted(p.name[:-5] for p in files(CONFIGS).iterdir() if p.name.endswith(".yaml"))


def preset_text(name: str) -> str:
    return files(CONFIGS).joinpath(f"{name}.yaml").read_text()


def sweep_spec(name: str):
    """The shipped sweep spec ``sweeps/NAME`` (a Traversable: is_file, read_text)."""
    return files(SWEEP_SPECS).joinpath(name)

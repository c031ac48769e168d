"""The presets against the dataclass defaults they describe."""
from bh_drake.config import to_dict
from bh_drake.load import load_config


def _flat(doc, prefix=""):
    for key, value in doc.items():
        if isinstance(value, dict):
            yield from _flat(value, f"{prefix}{key}.")
        else:
            yield f"{prefix}{key}", value


def _differences(a, b) -> dict:
    fa, fb = dict(_flat(to_dict(a))), dict(_flat(to_dict(b)))
    return {k: (fa.get(k), fb.get(k)) for k in sorted(fa.keys() | fb.keys())
            if fa.get(k) != fb.get(k)}


def test_the_default_preset_is_the_dataclass_defaults():
    """configs/default.yaml says it writes the defaults out; it once kept the
    fixed-gain joint HOSM after the adaptive one became the default, so
    `--config default` ran another controller than no --config."""
    assert _differences(load_config("default"), load_config()) == {}


def test_the_fast_preset_is_the_default_with_point_contact():
    assert _differences(load_config("fast"), load_config()) == {
        "plant.contact_model": ("point", "hydroelastic_with_fallback"),
        "preset": ("fast", "default")}

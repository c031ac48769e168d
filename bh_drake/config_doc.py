"""docs/config.md, written from the config's dataclasses (bh_drake.config):
every key with its default, its type and what it means, the comment beside
or above its field (the one source of that text). A test checks that the
file is current (tests/test_docs.py)."""
from __future__ import annotations

import dataclasses as dc
import inspect
import io
import tokenize
import typing

from .config import Config, ConfigError, allowed_for, apply_override, driver_variants, to_dict
from .hand_interface.table import import_hands
from .validation import validate

HEADER = """# Config keys

Generated from `bh_drake/config.py` and the config types the hands register, by
`python -m bh_drake.docs render` (`make docs`); edit the dataclasses' comments, not this file.
Units are SI. A config is the dataclass defaults, then a YAML file or preset (`--config paper`),
then `--set dotted.key=value` overrides. Values out of range are refused before anything is
built, with one line naming the key (`bh_drake/validation.py`, and each hand's
`check_config`). Drake's own config types keep Drake's documentation: `plant` is a
`MultibodyPlantConfig`, `simulator` a `SimulatorConfig`. `hand.driver` is a typed variant, one
of the types the hands register ({variants}; docs/hands.md).
"""


def _comments(cls) -> dict:
    """{field: its comment}: the comment at the end of its line, else the
    comment lines right above it."""
    source = inspect.getsource(cls)
    lines = source.splitlines()
    comments = {}
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            comments.setdefault(tok.start[0], tok.string.lstrip("# ").strip())
    out = {}
    for field in dc.fields(cls):
        row = next((i for i, text in enumerate(lines, 1)
                    if text.strip().startswith(f"{field.name}:")), None)
        if row is None:
            continue
        above, k = [], row - 1
        while k in comments and lines[k - 1].strip().startswith("#"):
            above.insert(0, comments[k])
            k -= 1
        text = " ".join(above) if above else comments.get(row, "")
        if above and row in comments:
            text = f"{text} {comments[row]}"
        out[field.name] = text
    return out


def _value(x) -> str:
    if isinstance(x, dict):
        inner = ", ".join(f"{k}: {v}" for k, v in x.items() if k != "_tag")
        return f"{x.get('_tag', '')} {{{inner}}}".strip()
    return f"{x}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|")


# Probes of each check: a value out of every range the checks know.
PROBES = {float: "-1", int: "-1", str: "not-a-choice"}


def _allowed(key: str, ftype) -> str:
    """What validation allows for ``key``: the checks' own words for a probe
    value out of range ('' if the probe passes: no range)."""
    probe = PROBES.get(ftype)
    if probe is None:
        return ""
    try:
        validate(apply_override(Config(), f"{key}={probe}"))
    except ConfigError as e:
        return e.allowed if e.key.split("[")[0] == key else ""
    return ""


def _rows(cls, prefix: str, defaults: dict) -> list[str]:
    hints = typing.get_type_hints(cls)
    notes = _comments(cls)
    rows = []
    for f in dc.fields(cls):
        key, ftype, default = f"{prefix}{f.name}", hints[f.name], defaults[f.name]
        if dc.is_dataclass(ftype):
            rows += _section(ftype, f"{key}.", default)
            continue
        what = notes.get(f.name, "")
        kind = allowed_for(ftype)
        if typing.get_args(ftype) and typing.get_origin(ftype) is not list:
            kind = "a tagged variant: " + ", ".join(f"!{t.__name__}"
                                                    for t in typing.get_args(ftype))
            default = {**default, "_tag": "!" + type(_attr(Config(), key)).__name__}
        allowed = _allowed(key, ftype)
        rows.append(f"| `{key}` | `{_value(default)}` | {kind} | {_cell(what)} |"
                    f" {_cell(allowed)} |")
    return rows


def _attr(node, key: str):
    for part in key.split("."):
        node = getattr(node, part)
    return node


def _section(cls, prefix: str, defaults: dict) -> list[str]:
    doc = (cls.__doc__ or "").strip()
    generated = doc.startswith(f"{cls.__name__}(")       # dataclass's own signature
    doc = "" if generated else " ".join(doc.split())
    rows = [f"| **`{prefix[:-1]}`** | | | {_cell(doc)} | |"] if doc else []
    return rows + _rows(cls, prefix, defaults)


def _drake_rows(name: str, defaults: dict) -> list[str]:
    kind = type(getattr(Config(), name)).__name__
    return [f"| `{name}.{k}` | `{_value(x)}` | Drake's `{kind}` | | {_cell(_allowed(f'{name}.{k}', type(x)))} |"
            for k, x in defaults.items()]


def markdown() -> str:
    import_hands()          # the variants the hands register, before any is read
    defaults = to_dict(Config())
    rows = ["| key | default | type | meaning | allowed (the checks' words) |",
            "|---|---|---|---|---|"]
    hints = typing.get_type_hints(Config)
    notes = _comments(Config)
    for f in dc.fields(Config):
        ftype = hints[f.name]
        if dc.is_dataclass(ftype):
            rows += _section(ftype, f"{f.name}.", defaults[f.name])
        elif ftype.__module__.startswith("pydrake"):
            rows += _drake_rows(f.name, defaults[f.name])
        else:
            rows.append(f"| `{f.name}` | `{_value(defaults[f.name])}` | {allowed_for(ftype)} "
                        f"| {_cell(notes.get(f.name, ''))} | {_cell(_allowed(f.name, ftype))} |")
    variants = " or ".join(f"`!{t.__name__} {{...}}`" for t in driver_variants())
    return HEADER.format(variants=variants) + "\n" + "\n".join(rows) + "\n"


"""The rule for numbers in the hand-written docs (docs/*.md but the generated
pages): a decimal outside a generated block and outside code is a parameter,
a value the presets, the sweep and tuning specs, the models or the package's
own constants hold. A result is none of these: it lives in a generated block,
written from a JSON file by a command the doc names."""
from __future__ import annotations

import ast
import math
import re
from functools import lru_cache
from pathlib import Path

from bh_drake.config import to_dict
from bh_drake.load import load_config

ROOT = Path(__file__).resolve().parents[1]
NUMBER = re.compile(r"\d+\.\d+(?:[eE][-+]?\d+)?")
DECIMAL = re.compile(r"(?<![\w.])(?:\d+(?:\.\d+)?[eE][-+]?\d+|\d+\.\d+)(?![\w.])")
# A version is not a quantity: "Drake 1.51", "YAML 1.1", "Changed in 0.3".
VERSION = re.compile(r"(Drake|YAML|Python|[Cc]hanged in|version) $")
GENERATED = re.compile(r"<!-- generated:(\w+) -->.*?<!-- end generated:\1 -->", re.S)


def _numbers(tree) -> set[float]:
    if isinstance(tree, dict):
        return set().union(*map(_numbers, tree.values())) if tree else set()
    if isinstance(tree, (list, tuple)):
        return set().union(*map(_numbers, tree)) if tree else set()
    if isinstance(tree, bool) or not isinstance(tree, (int, float)):
        return set()
    return {float(tree)}


@lru_cache(maxsize=1)
def parameters() -> frozenset[float]:
    values = set()
    for preset in sorted(p.stem for p in (ROOT / "configs").glob("*.yaml")):
        values |= _numbers(to_dict(load_config(preset)))
    for text_file in [*(ROOT / "configs").glob("*.yaml"), *(ROOT / "sweeps").rglob("*.yaml"),
                      *(ROOT / "models").glob("*.sdf")]:
        values |= {float(x) for x in NUMBER.findall(text_file.read_text())}
    for source in (ROOT / "bh_drake").rglob("*.py"):
        values |= {float(n.value) for n in ast.walk(ast.parse(source.read_text()))
                   if isinstance(n, ast.Constant) and type(n.value) in (int, float)}
    return frozenset(values)


def is_parameter(x: float) -> bool:
    return any(math.isclose(x, p, rel_tol=1e-9) for p in parameters())


def prose_lines(text: str):
    """(line number, line) outside generated blocks, fenced and indented code."""
    text = GENERATED.sub(lambda m: "\n" * m.group(0).count("\n"), text)
    fenced = False
    for i, line in enumerate(text.splitlines(), 1):
        if line.startswith("```"):
            fenced = not fenced
        elif not fenced and not line.startswith("    "):
            yield i, line


def typed_results(path: Path) -> list[str]:
    """Each decimal of ``path``'s prose that is no parameter, as 'file:line: x'."""
    out = []
    for i, line in prose_lines(path.read_text()):
        # Inline code (a command, a --set) quotes input, not a result.
        line = re.sub(r"`[^`]*`", "", line)
        for m in DECIMAL.finditer(line):
            if VERSION.search(line[:m.start()]) or is_parameter(float(m.group())):
                continue
            out.append(f"{path.name}:{i}: {m.group()}")
    return out

"""What a Dask worker runs for one (sample, controller): plain data in and out.

The worker builds its own diagram from the config dict (Diagrams and
Contexts do not pickle) and shows nothing (no Meshcat, no progress bars).
A Python exception becomes an ``error`` outcome with a one-line message
here, so Dask's ``retries`` (which would rerun a deterministic failure) are
not used; only a worker process that dies reaches the scheduler.
"""
from __future__ import annotations

import copy
import functools
import subprocess
import time
from importlib import metadata
from pathlib import Path

import bh_drake

# The module, not its names: a test replaces table.run_plain.
from ..experiments import table


def one_line(e: BaseException) -> str:
    """``Type: first line of the message``."""
    text = str(e).strip()
    first = text.splitlines()[0] if text else ""
    return f"{type(e).__name__}: {first}" if first else type(e).__name__


def with_controller(experiment: str, config: dict, controller: str) -> dict:
    """``config`` with the experiment's controller list set to [controller]:
    the run checks (and imports) only the controller it runs."""
    section, field = table.EXPERIMENTS[experiment].controllers_key.split(".")
    config = copy.deepcopy(config)
    config[section][field] = [controller]
    return config


def run_task(experiment: str, config: dict, controller: str) -> dict:
    """One run on a worker. Returns {"status": "ok" | "error", "ok": bool,
    "message": str, "wall_s": s of wall time of the whole task (diagram
    build and simulation), "values": the run's metrics, "versions": {...}}.
    A run that stopped early (``ok`` False, e.g. the object dropped) is
    status ok with its metrics and message."""
    start = time.perf_counter()
    try:
        run = table.run_plain(experiment, config, [controller], quiet=True)[controller]
    except Exception as e:        # any failure of one sample is that row's result
        return {"status": "error", "ok": False, "message": one_line(e),
                "wall_s": time.perf_counter() - start, "values": {},
                "versions": versions()}
    values = {k: _plain(v) for k, v in run.metrics.items()}
    return {"status": "ok", "ok": bool(run.status.ok), "message": str(run.status.message),
            "wall_s": time.perf_counter() - start, "values": values, "versions": versions()}


def _plain(v):
    """numpy scalars as Python ones (exact)."""
    return v.item() if hasattr(v, "item") and getattr(v, "shape", None) == () else v


@functools.lru_cache(maxsize=1)
def versions() -> dict:
    """bh_drake's and drake's versions and the git sha of the bh_drake source
    tree ("" if it is not a git checkout; "-dirty" if its tracked files differ)."""
    try:
        drake = metadata.version("drake")
    except metadata.PackageNotFoundError:
        drake = ""
    return {"bh_drake_version": _package_version(), "drake_version": drake,
            "git_sha": _git_sha(Path(bh_drake.__file__).resolve().parent)}


def _package_version() -> str:
    v = getattr(bh_drake, "__version__", None)
    if v:
        return str(v)
    try:
        return metadata.version("bh_drake")
    except metadata.PackageNotFoundError:
        return ""


def _git_sha(package_dir: Path) -> str:
    def git(*args):
        return subprocess.run(["git", "-C", str(package_dir), *args], capture_output=True,
                              text=True, timeout=10)
    try:
        head = git("rev-parse", "HEAD")
        # The package must be tracked there (not an install inside another repo).
        tracked = git("ls-files", "--error-unmatch", "__init__.py")
        if head.returncode != 0 or tracked.returncode != 0:
            return ""
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", ".")
    except (OSError, subprocess.SubprocessError):
        return ""
    return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")

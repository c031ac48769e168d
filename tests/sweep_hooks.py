"""Test-only hooks of the sweep tests (never used by bh_drake itself).

``crashing_hosm`` is a joint controller (the registry's ``hosm``) named by its
dotted path ``sweep_hooks:crashing_hosm``. Inside a Dask worker, and only
there, its factory misbehaves according to the JSON in the environment
variable BH_DRAKE_TEST_CRASH, chosen by the sample's disturbance.frequency
(Hz):

    {"dir": "/tmp/markers", "once": [2.0], "always": [3.0], "error": [4.0]}

- ``once``: the first attempt kills its worker process (``os._exit``),
  leaving the marker file ``once-<f>`` in ``dir``; later attempts run;
- ``always``: every attempt kills its worker (a marker ``always-<f>-<pid>`` each);
- ``error``: the factory raises RuntimeError (a Python error, not a crash).

In the driver (the spec's checks) the factory always builds the controller.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

ENV = "BH_DRAKE_TEST_CRASH"
EXIT_CODE = 17


def in_dask_worker() -> bool:
    try:
        from distributed import get_worker
        get_worker()
    except (ImportError, ValueError):
        return False
    return True


def crashing_hosm(controller_plant, cfg, setup):
    plan = json.loads(os.environ.get(ENV, "{}"))
    f = float(cfg.disturbance.frequency)
    if plan and in_dask_worker():
        markers = Path(plan["dir"])
        if f in plan.get("always", []):
            (markers / f"always-{f}-{os.getpid()}").touch()
            os._exit(EXIT_CODE)
        marker = markers / f"once-{f}"
        if f in plan.get("once", []) and not marker.exists():
            marker.touch()
            os._exit(EXIT_CODE)
        if f in plan.get("error", []):
            raise RuntimeError(f"test error at disturbance.frequency={f}")
    from bh_drake.registry import REGISTRY
    return REGISTRY["joint"]["hosm"].factory(controller_plant, cfg, setup)

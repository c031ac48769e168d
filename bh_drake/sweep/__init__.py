"""Monte Carlo robustness sweeps of the experiments on Dask distributed.

A sweep is a YAML spec (``spec``): an experiment, its controllers, sampled
config parameters and success bounds on its metrics. The driver draws every
sample (``sampling``), checks each sample's config, and sends one task per
(sample, controller) to Dask workers (``engine``), each of which builds its
own diagram from plain data (``task``). Rows arrive into Parquet part files
(``results``), resumable; ``report`` summarises and plots them, ``replay``
reruns one row. ``run`` ties these together; ``cli`` registers the
``sweep``, ``sweep-report`` and ``sweep-replay`` subcommands.

Importing this package imports neither Dask nor Drake.
"""

__all__ = ["run_sweep", "SweepOptions", "load_results", "build_report", "replay_sample", "run_tasks"]


def __getattr__(name):
    # Lazy: every sweep module imports this package first; eager imports here
    # would load all of them, and the experiments, into each.
    if name in ("run_sweep", "SweepOptions"):
        from . import run
        return getattr(run, name)
    if name == "load_results":
        from .results import load_results
        return load_results
    if name == "build_report":
        from .report import build_report
        return build_report
    if name == "replay_sample":
        from .replay import replay_sample
        return replay_sample
    if name == "run_tasks":
        from ..parallel import run_tasks
        return run_tasks
    raise AttributeError(name)

"""A parallel map on Dask distributed, on the loopback interface: ``run_tasks``
for any list of independent plain-data calls, and the cluster the sweeps use
(``open_client``). A leaf: it imports none of bh_drake's experiments or sweeps.

Why the scheduler settings (``DASK_SETTINGS``) are what they are:

- ``distributed.scheduler.allowed-failures = 2``: when a worker process dies
  (segfault, ``os._exit``, the nanny's memory limit) the scheduler reruns
  each task the worker was running elsewhere and counts the death against
  it; past 2 deaths (3 attempts) the task fails with ``KilledWorker`` and its
  row is status ``crashed``. One death is often not the task's fault (a
  neighbour's memory, a lost node); three in a row of a deterministic
  simulation are. Dask's default is 3; each attempt costs a worker restart.
- ``distributed.scheduler.worker-saturation = 1.0``: with one thread per
  worker, a worker holds exactly the task it runs and the rest wait on the
  scheduler, so a death counts only against the task that caused it and
  the queued samples go to the surviving workers. (Dask queues a group only
  when it has more than twice as many tasks as threads; in a smaller sweep
  every task is sent out at once, and a death also counts against the tasks
  waiting on that worker.)

Dask's ``retries`` cover Python exceptions only and are not used: a task
catches its own exceptions (``bh_drake.sweep.task.run_task``) and a deterministic failure
would fail again. The nanny sets OMP_NUM_THREADS=1 (and the MKL/OpenBLAS
ones) in each worker, and workers start with ``spawn``, so each imports
bh_drake afresh and builds its own diagrams. With ``--scheduler`` these are
the settings of whoever started that scheduler (README, "Robustness sweeps", shows the
environment variables).
"""
from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import logging
import os
import sys
import time

LOOPBACK = "127.0.0.1"
DASHBOARD_PORT = 8787
ALLOWED_FAILURES = 2
DASK_SETTINGS = {"distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
                 "distributed.scheduler.worker-saturation": 1.0}


class ClusterUnreachable(OSError):
    """The scheduler at the given address did not answer (one line)."""


def default_workers() -> int:
    """The cores this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def has_dashboard_support() -> bool:
    """Dask's dashboard needs bokeh (the extra bh_drake[dashboard])."""
    return importlib.util.find_spec("bokeh") is not None


def cluster_kwargs(workers: int, dashboard: bool = False, quiet: bool = False) -> dict:
    """LocalCluster's arguments: worker processes of one thread each, the
    scheduler, the nannies and the workers all bound to 127.0.0.1; no
    dashboard unless asked (then on 127.0.0.1:8787, or a free port).

    Dask's scheduler always serves a few HTTP routes (health, metrics);
    without the dashboard they go to a free port of 127.0.0.1 rather than
    8787, so the sweep never takes the port a dashboard would use."""
    http = f"{LOOPBACK}:{DASHBOARD_PORT if dashboard else 0}"
    return {"n_workers": workers, "threads_per_worker": 1, "processes": True,
            "host": LOOPBACK, "protocol": "tcp",
            "dashboard_address": http if dashboard else None,
            "scheduler_kwargs": {"dashboard": dashboard, "dashboard_address": http},
            "worker_dashboard_address": None,
            "silence_logs": logging.CRITICAL if quiet else logging.WARNING}


@contextlib.contextmanager
def open_client(workers: int | None = None, scheduler: str | None = None,
                dashboard: bool = False, quiet: bool = False):
    """A distributed Client: of the cluster at ``scheduler`` (tcp://HOST:PORT),
    or of a LocalCluster of ``workers`` processes (default: the cores) that
    is closed on exit."""
    # Dask is imported when a cluster is opened: importing bh_drake (and the
    # CLI) does not pay for it.
    import dask
    from distributed import Client, LocalCluster
    with dask.config.set(DASK_SETTINGS):
        if scheduler:
            try:
                client = Client(scheduler, timeout="30s")
            except OSError as e:
                raise ClusterUnreachable(f"{scheduler}: {str(e).strip().splitlines()[0]}") \
                    from None
            try:
                yield client
            finally:
                client.close()
            return
        with LocalCluster(**cluster_kwargs(workers or default_workers(), dashboard,
                                           quiet)) as cluster, Client(cluster) as client:
            if dashboard:
                print(f"Dask dashboard: {client.dashboard_link}", file=sys.stderr, flush=True)
            yield client


def token_of(text: str) -> str:
    """A short hex digest naming one sweep's (or call list's) tasks."""
    return hashlib.sha1(text.encode()).hexdigest()[:12]


def _call(fn, args: tuple):
    """On a worker: ``fn(*args)``; ``fn`` a callable or "package.module:function"."""
    if isinstance(fn, str):
        module, _, name = fn.partition(":")
        fn = getattr(importlib.import_module(module), name)
    return fn(*args)


def _as_args(item) -> tuple:
    return item if isinstance(item, tuple) else (item,)


def run_tasks(fn, args_list, workers: int | None = None, scheduler: str | None = None,
              quiet: bool = True) -> list:
    """``[fn(*args) for args in args_list]``, the calls spread over Dask
    workers, returned in order; equal to the serial run's for plain-data
    calls. ``fn``: a picklable callable or "package.module:function" (imported
    on the worker); a tuple item is unpacked into arguments, anything else is
    the one argument. ``workers`` <= 1 (and no ``scheduler``) runs here, in
    order; otherwise a loopback LocalCluster of ``workers`` processes
    (default: the cores, at most one per call). The first failing call's
    exception is raised, as in a serial loop."""
    items = [_as_args(a) for a in args_list]
    n = min(workers or default_workers(), max(1, len(items)))
    if scheduler is None and n <= 1:
        return [_call(fn, a) for a in items]
    token = token_of(f"{fn!r}{time.time_ns()}{os.getpid()}")
    with open_client(n, scheduler, quiet=quiet) as client:
        futures = client.map(_call, [fn] * len(items), items,
                             key=[f"bh_task-{token}-{i}" for i in range(len(items))],
                             pure=False)
        try:
            return client.gather(futures)
        finally:
            client.cancel(futures)

"""A sweep's submission to the cluster (``bh_drake.parallel``, where the
scheduler settings are explained): one ``task.run_task`` per (sample,
controller) with an explicit key, and the results as they finish.
"""
from __future__ import annotations

import asyncio
import time

from ..parallel import token_of
from .task import run_task

__all__ = ["token_of", "task_key", "submit_runs", "finished"]


def task_key(token: str, sample_id: int, controller: str) -> str:
    """The explicit Dask key of one (sample, controller) task."""
    return f"bh_sweep-{token}-{sample_id}-{controller}"


def submit_runs(client, experiment: str, runs: list[tuple[int, str, dict]],
                token: str) -> tuple[list, dict]:
    """One ``task.run_task`` per (sample_id, controller, config dict):
    (futures, {key: (sample_id, controller)}). ``pure=False`` with explicit keys."""
    if not runs:
        return [], {}
    keys = [task_key(token, sid, ctrl) for sid, ctrl, _ in runs]
    futures = client.map(run_task, [experiment] * len(runs), [c for _, _, c in runs],
                         [ctrl for _, ctrl, _ in runs], key=keys, pure=False)
    return futures, {k: (sid, ctrl) for k, (sid, ctrl, _) in zip(keys, runs)}


def finished(futures, on_idle=None, poll_s: float = 0.05):
    """Yields (future, result, error) as ``futures`` finish, in completion
    order; ``error`` is the exception (e.g. KilledWorker) or None. Each future
    is released once yielded. ``on_idle()`` is called while none is ready.
    ``futures`` may be a distributed ``as_completed`` that grows while it is
    read (a tune adds each new trial's futures to it)."""
    # distributed is a heavy import, only a running sweep needs it.
    from distributed import as_completed
    pending = futures if isinstance(futures, as_completed) else as_completed(list(futures))
    while not pending.is_empty():
        batch = pending.next_batch(block=False) if pending.has_ready() else []
        if not batch:
            if on_idle is not None:
                on_idle()
            time.sleep(poll_s)
            continue
        for fut in batch:
            try:
                result, error = fut.result(), None
            except (Exception, asyncio.CancelledError) as e:
                result, error = None, e
            fut.release()
            yield fut, result, error



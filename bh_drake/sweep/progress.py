"""The sweep's progress bar on stderr: runs done of all, samples done, ETA,
and the running success count of each controller. Off with ``quiet`` or when
stderr is not a terminal."""
from __future__ import annotations

import sys
from collections import Counter


class SweepProgress:
    """Counts rows as they arrive (``add``); shows them in a tqdm bar if enabled.

    ``done_rows``: the rows already written (a resumed sweep) as
    (sample_id, controller, success) triples."""

    def __init__(self, controllers, n_samples: int, done_rows=(), quiet: bool = False):
        self.controllers = list(controllers)
        self.n_samples = n_samples
        self.total = n_samples * len(self.controllers)
        self.successes = Counter()
        self.runs = Counter()
        self._per_sample = Counter()
        for sid, ctrl, ok in done_rows:
            self._count(sid, ctrl, ok)
        self.bar = None if quiet or not sys.stderr.isatty() else self._open()

    def _open(self):
        from tqdm import tqdm                 # only when a bar is shown
        bar = tqdm(total=self.total, initial=sum(self.runs.values()), unit="run",
                   file=sys.stderr, dynamic_ncols=True, desc=self._desc())
        bar.set_postfix_str(self._postfix(), refresh=False)
        return bar

    def _count(self, sample_id: int, controller: str, success: bool) -> None:
        self.runs[controller] += 1
        self.successes[controller] += bool(success)
        self._per_sample[sample_id] += 1

    @property
    def samples_done(self) -> int:
        """Samples whose every controller has a row."""
        n = len(self.controllers)
        return sum(1 for c in self._per_sample.values() if c >= n)

    def _desc(self) -> str:
        return f"sweep {self.samples_done}/{self.n_samples} samples"

    def _postfix(self) -> str:
        return " ".join(f"{c} {self.successes[c]}/{self.runs[c]} ok" for c in self.controllers)

    def add(self, row: dict) -> None:
        self._count(row["sample_id"], row["controller"], row["success"])
        if self.bar is not None:
            self.bar.set_description_str(self._desc(), refresh=False)
            self.bar.set_postfix_str(self._postfix(), refresh=False)
            self.bar.update(1)

    def refresh(self) -> None:
        if self.bar is not None:
            self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

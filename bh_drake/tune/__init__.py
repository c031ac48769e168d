"""``bh-drake tune``: a controller's gains searched by Optuna over a sweep's
uncertainty, on the sweep engine (``study``); the spec (``spec``), the trial's
score (``objective``), the folder's files (``files``), the report and figures
(``report``, ``plots``) and the subcommands (``cli``).

Importing this package imports neither Optuna, Dask nor Drake.
"""

"""The tune subcommands, registered on bh_drake.cli's parser by one call:

    bh-drake tune SPEC.yaml --out DIR [--trials N] [--workers W | --scheduler ADDR]
                  [--resume] [--no-heldout] [--quiet]
    bh-drake tune-report DIR

A bad spec, argument or folder exits with code 2 and one line on stderr
before anything runs.
"""
from __future__ import annotations

import sys
from pathlib import Path

from ..sweep.cli import SCHEMES, cluster_job, count_arg
from ..sweep.spec import SpecError
from .report import build_tune_report, format_tune_summary
from .study import TuneOptions, run_tune

HELP = {"tune": "search a controller's gains over a sweep's uncertainty (Optuna on Dask)",
        "tune-report": "rebuild a study's trials.parquet, best.yaml, summary and figures"}


def add_tune_commands(sub) -> None:
    s = sub.add_parser("tune", help=HELP["tune"])
    s.add_argument("spec", nargs="?", type=Path, metavar="SPEC.yaml",
                   help="the tune spec (optional with --resume: DIR/spec.yaml)")
    s.add_argument("--out", type=Path, required=True, help="output folder")
    s.add_argument("--trials", type=count_arg, help="the study's trials (the spec's otherwise)")
    where = s.add_mutually_exclusive_group()
    where.add_argument("--workers", type=count_arg, help="local worker processes (default: "
                       "the cores); as many trials run at once")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask cluster, tcp://HOST:PORT")
    s.add_argument("--resume", action="store_true",
                   help="go on with the study in DIR: its unfinished trials, then new ones")
    s.add_argument("--no-heldout", dest="heldout", action="store_false",
                   help="skip the spec's held-out sweeps (tune.heldout)")
    s.add_argument("--quiet", action="store_true", help="no progress lines")
    s.set_defaults(handler=tune_main)
    r = sub.add_parser("tune-report", help=HELP["tune-report"])
    r.add_argument("dir", type=Path, metavar="DIR")
    r.set_defaults(handler=tune_report_main)


def _error(message: str, code: int = 2) -> int:
    print(f"bh-drake: error: {message}", file=sys.stderr)
    return code


def tune_main(args) -> int:
    if args.spec is None and not args.resume:
        return _error("a SPEC.yaml is required (or --resume of a tune's --out folder)")
    if args.scheduler and not args.scheduler.startswith(SCHEMES):
        return _error(f"--scheduler {args.scheduler!r} (allowed: an address "
                      f"{' or '.join(s + 'HOST:PORT' for s in SCHEMES[:2])})")
    doc, code = cluster_job(lambda: run_tune(args.spec, args.out, TuneOptions(
        trials=args.trials, workers=args.workers, scheduler=args.scheduler,
        resume=args.resume, quiet=args.quiet, heldout=args.heldout)),
        f"tune interrupted; the study is in {args.out} (bh-drake tune --resume --out DIR "
        "goes on)")
    if code is not None:
        return code
    print(format_tune_summary(doc))
    if doc.get("unfinished_trials"):
        return _error(f"{doc['unfinished_trials']} trials got no result from the cluster; "
                      "rerun with --resume", 1)
    print(f"outputs in {args.out}")
    return 0


def tune_report_main(args) -> int:
    try:
        doc = build_tune_report(args.dir)
    except SpecError as e:
        return _error(str(e))
    print(format_tune_summary(doc))
    print(f"trials, best.yaml, summary and figures in {args.dir}")
    return 0

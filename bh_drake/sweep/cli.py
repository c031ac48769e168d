"""The sweep subcommands, registered on bh_drake.cli's parser by one call:

    bh-drake sweep SPEC.yaml --out DIR [--samples N] [--config NAME | --fast]
                   [--workers W | --scheduler ADDRESS] [--resume] [--dashboard] [--quiet]
    bh-drake sweep-report DIR
    bh-drake sweep-replay DIR SAMPLE_ID [--controller C] [--meshcat]
    bh-drake sweep-compare DIR_A DIR_B

A bad spec, argument or folder exits with code 2 and one line on stderr
before anything runs. Dask is imported only when a sweep runs.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .. import parallel
from ..visualization import start_meshcat
from .compare import format_comparison, write_comparison
from .replay import describe, replay_sample
from .report import build_report, format_summary
from .run import SweepOptions, run_sweep
from .spec import SpecError

HELP = {"sweep": "Monte Carlo robustness sweep of an experiment on Dask (a YAML spec)",
        "sweep-report": "rebuild a sweep's summary.json and figures from its Parquet rows",
        "sweep-replay": "rerun one row of a sweep (its figures, optionally in Meshcat)",
        "sweep-compare": "agreement of two sweeps of the same draws (e.g. --fast beside "
                         "the default)"}
SCHEMES = ("tcp://", "tls://", "inproc://", "ucx://")


def count_arg(text: str) -> int:
    """argparse type of a count (an integer >= 1): the sweep and tune command lines'."""
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"an integer >= 1, not {text!r}")
    return n


def _sample_id(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(f"an integer >= 0, not {text!r}")
    return n


def add_sweep_commands(sub) -> None:
    """Adds ``sweep``, ``sweep-report`` and ``sweep-replay`` to the
    subparsers ``sub``; each sets ``handler`` (args -> exit code)."""
    s = sub.add_parser("sweep", help=HELP["sweep"])
    s.add_argument("spec", nargs="?", type=Path, metavar="SPEC.yaml",
                   help="the sweep spec (optional with --resume: DIR/spec.yaml)")
    s.add_argument("--out", type=Path, required=True, help="output folder")
    s.add_argument("--samples", type=count_arg, help="random draws per grid cell (the spec's "
                   "samples otherwise)")
    preset = s.add_mutually_exclusive_group()
    preset.add_argument("--config", metavar="NAME", help="a preset or YAML file (a tuned "
                        "best.yaml) under the spec's base "
                        "(the spec's config: key otherwise), e.g. fast or paper")
    preset.add_argument("--fast", dest="config", action="store_const", const="fast",
                        help="the fast preset (configs/fast.yaml: point contact); "
                        "README: Performance")
    where = s.add_mutually_exclusive_group()
    where.add_argument("--workers", type=count_arg, help="local worker processes (default: "
                       "the cores)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="an existing Dask cluster, tcp://HOST:PORT")
    s.add_argument("--resume", action="store_true",
                   help="run only the (sample, controller) pairs DIR has no row of")
    s.add_argument("--dashboard", action="store_true",
                   help="the local cluster's Dask dashboard, on 127.0.0.1 (needs bokeh)")
    s.add_argument("--quiet", action="store_true",
                   help="no progress bar (none is shown when stderr is not a TTY)")
    s.set_defaults(handler=sweep_main)
    r = sub.add_parser("sweep-report", help=HELP["sweep-report"])
    r.add_argument("dir", type=Path, metavar="DIR")
    r.set_defaults(handler=report_main)
    p = sub.add_parser("sweep-replay", help=HELP["sweep-replay"])
    p.add_argument("dir", type=Path, metavar="DIR")
    p.add_argument("sample_id", type=_sample_id, metavar="SAMPLE_ID")
    p.add_argument("--controller", help="the row's controller (default: the spec's first)")
    p.add_argument("--meshcat", action="store_true",
                   help="show the rerun in Meshcat (localhost only) and write replay.html")
    p.set_defaults(handler=replay_main)
    c = sub.add_parser("sweep-compare", help=HELP["sweep-compare"])
    c.add_argument("dir_a", type=Path, metavar="DIR_A")
    c.add_argument("dir_b", type=Path, metavar="DIR_B")
    c.set_defaults(handler=compare_main)


def _error(message: str, code: int = 2) -> int:
    print(f"bh-drake: error: {message}", file=sys.stderr)
    return code


def _argument_problem(args) -> str:
    if args.spec is None and not args.resume:
        return "a SPEC.yaml is required (or --resume of a sweep's --out folder)"
    if args.scheduler and not args.scheduler.startswith(SCHEMES):
        return (f"--scheduler {args.scheduler!r} (allowed: an address "
                f"{' or '.join(s + 'HOST:PORT' for s in SCHEMES[:2])})")
    if args.dashboard and args.scheduler:
        return "--dashboard with --scheduler (allowed: --dashboard for the local " \
               "cluster; an existing cluster has its own)"
    if args.dashboard:
        if not parallel.has_dashboard_support():
            return "--dashboard needs the bokeh package (allowed: pip install " \
                   "'bh_drake[dashboard]' or 'bokeh>=3.1', or run without --dashboard)"
    return ""


def cluster_job(run, interrupted: str):
    """(run(), None), or (None, the exit code) when it raised: a bad spec (2),
    an unreachable cluster (1) or Ctrl-C (130, ``interrupted`` printed: where
    the work so far is and how --resume goes on). sweep's and tune's."""
    try:
        return run(), None
    except SpecError as e:
        return None, _error(str(e))
    except parallel.ClusterUnreachable as e:
        return None, _error(f"cannot reach the cluster {e}", 1)
    except KeyboardInterrupt:
        print(f"bh-drake: {interrupted}", file=sys.stderr)
        return None, 130


def sweep_main(args) -> int:
    problem = _argument_problem(args)
    if problem:
        return _error(problem)
    outcome, code = cluster_job(lambda: run_sweep(args.spec, args.out, SweepOptions(
        samples=args.samples, workers=args.workers, scheduler=args.scheduler,
        resume=args.resume, dashboard=args.dashboard, quiet=args.quiet,
        config=args.config)), f"sweep interrupted; the rows that arrived are in {args.out} "
        "(bh-drake sweep --resume --out DIR finishes it)")
    if code is not None:
        return code
    doc = json.loads((Path(args.out) / "summary.json").read_text())
    print(format_summary(doc))
    if outcome.unfinished:
        print(f"bh-drake: {outcome.unfinished} runs got no result from the cluster; "
              f"rerun with --resume", file=sys.stderr)
        return 1
    print(f"outputs in {args.out}")
    return 0


def report_main(args) -> int:
    try:
        doc = build_report(args.dir)
    except SpecError as e:
        return _error(str(e))
    print(format_summary(doc))
    print(f"summary and figures in {args.dir}")
    return 0


def replay_main(args) -> int:
    meshcat = None
    try:
        if args.meshcat:
            meshcat = start_meshcat()
        doc = replay_sample(args.dir, args.sample_id, args.controller, meshcat)
    except SpecError as e:
        return _error(str(e))
    print(describe(doc))
    print(f"outputs in {Path(args.dir) / 'replay' / str(args.sample_id)}")
    return 0 if doc["match"] or not doc["stored_row_found"] else 1


def compare_main(args) -> int:
    try:
        doc, path = write_comparison(args.dir_a, args.dir_b)
    except SpecError as e:
        return _error(str(e))
    print(format_comparison(doc))
    print(f"comparison in {path}")
    return 0

"""``planner sweep SWEEP [--out DIR] [--workers N] [--scheduler ADDRESS]``: plan every
case of a sweep file and write ``DIR/results.csv`` and ``DIR/sweep.png``.

Exit status 0 when the sweep ran, whatever its cases' outcomes (a failed case is a row
of the table); 2 when the sweep file or a case's scenario is wrong (nothing runs then).
Ctrl-C stops the sweep with the rows finished so far kept; the same command resumes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from planner import interrupts
from planner.errors import InputError
from planner.sweeps import SweepInterrupted, SweepProgress, read_sweep, sweep

EXIT_INTERRUPTED = 130  # SIGINT's; 143 after SIGTERM


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("sweep", help="sweep file (YAML)")
    parser.add_argument("--out", metavar="DIR",
                        help="output folder (default: out/<sweep name>/)")
    parser.add_argument("--workers", type=int, metavar="N",
                        help="local worker processes (default: the machine's cores)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="run the cases on this Dask distributed scheduler "
                             "(tcp://HOST:PORT) instead of local processes")
    parser.add_argument("--keep", action="store_true",
                        help="also write each case's trajectory files under DIR/cases/<case>/")
    parser.add_argument("--intervals", type=int, metavar="N",
                        help="collocation mesh intervals of every case (replaces the scenario's)")
    parser.add_argument("--scheme", metavar="NAME",
                        help="collocation scheme of every case, hermite_simpson or "
                             "trapezoidal (replaces the scenario's)")
    parser.add_argument("--quiet", "-q", action="store_true",
                        help="print nothing but errors")


def run(args: argparse.Namespace) -> int:
    overrides = {}
    if args.intervals is not None:
        overrides["collocation.intervals"] = args.intervals
    if args.scheme is not None:
        overrides["collocation.scheme"] = args.scheme
    if args.workers is not None and args.workers < 1:
        raise InputError(f"must be at least 1, got {args.workers}", key="--workers")
    if args.workers is not None and args.scheduler:
        raise InputError("give --workers or --scheduler, not both (a cluster's workers are "
                         "its own)", key="--workers")
    spec = read_sweep(args.sweep, overrides)
    out = Path(args.out) if args.out else Path("out") / spec.name
    progress = SweepProgress(quiet=args.quiet)
    clients = []

    def cluster_executor():
        clients.append(_connect(args.scheduler))  # after the cases are validated
        return clients[-1].get_executor(pure=False)

    try:
        result = sweep(spec, out, executor=cluster_executor if args.scheduler else None,
                       workers=args.workers, keep=args.keep, progress=progress)
    except SweepInterrupted as stop:
        progress.finish()
        c = stop.counts
        print(f"planner: interrupted: {c.done} of {c.total} cases are in {stop.table}; run "
              "the same command again to do the rest", file=sys.stderr)
        return 128 + int(interrupts.received[-1]) if interrupts.received else EXIT_INTERRUPTED
    finally:
        progress.finish()
        for client in clients:
            client.close()
    if not args.quiet:
        failed = result.failed
        print(f"{len(result.rows)} of {result.sweep.size} cases in {result.table} "
              f"({len(result.ran)} planned now, {result.resumed} from an earlier run, "
              f"{failed} failed) in {result.elapsed:.1f} s")
        if result.figure is not None:
            print(f"picture: {result.figure}")
    return 0


def _connect(address: str):
    """A Dask client of the scheduler at ``address``."""
    try:
        from distributed import Client
    except ImportError:
        raise InputError("needs Dask distributed (pip install 'planner[cluster]')",
                         key="--scheduler") from None
    if "://" not in address:
        address = f"tcp://{address}"
    try:
        return Client(address, timeout="10s")
    except (OSError, TimeoutError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address} ({exc})",
                         key="--scheduler") from None

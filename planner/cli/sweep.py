"""``planner sweep SWEEP [--out DIR] [--workers N] [--scheduler ADDRESS]``: plan every
case of a sweep file and write ``DIR/results.csv`` and ``DIR/sweep.png``.

Exit status 0 when the sweep ran, whatever its cases' outcomes (a failed case is a row
of the table); 2 when the sweep file or a case's scenario is wrong (nothing runs then).
Ctrl-C stops the sweep with the rows finished so far kept; the same command resumes.
"""

from __future__ import annotations

import argparse
import socket
import struct
import sys
import time
import urllib.parse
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
                             "(tcp://HOST:PORT, or HOST:PORT; IPv6 in brackets: "
                             "tcp://[::1]:8786) instead of local processes; it must "
                             "answer within 10 s")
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
    if args.scheduler is not None:
        scheduler_address(args.scheduler)  # a malformed address, before anything is read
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


CONNECT_TIMEOUT = 10.0  # [s] to reach the scheduler and receive its handshake
ADDRESS_FORM = "tcp://HOST:PORT (an IPv6 HOST in brackets, tcp://[::1]:8786)"
# the first thing a Dask scheduler sends on a new connection is its handshake: one
# message, a little-endian 8-byte length and then that many bytes (less than a kilobyte)
HANDSHAKE_MAX = 1 << 20


def scheduler_address(text: str) -> tuple[str, str, int]:
    """The Dask address of ``--scheduler`` ('tcp://' added when no scheme is given),
    with its host and port.

    Raises:
        InputError: not tcp://HOST:PORT.
    """
    given = text.strip()
    full = given if "://" in given else f"tcp://{given}"
    wrong = InputError(f"must be a Dask scheduler's address {ADDRESS_FORM}, got '{text}'",
                       key="--scheduler")
    try:
        parts = urllib.parse.urlsplit(full)
        port = parts.port
    except ValueError:  # an unclosed '[', a port that is no number or out of range
        raise wrong from None
    if (parts.scheme != "tcp" or not parts.hostname or port is None or port == 0
            or parts.path not in ("", "/") or parts.query or parts.fragment
            or parts.username is not None):
        raise wrong
    host = parts.hostname
    shown = f"[{host}]" if ":" in host else host
    return f"tcp://{shown}:{port}", host, port


def probe_scheduler(address: str, host: str, port: int,
                    timeout: float = CONNECT_TIMEOUT) -> None:
    """Connect to ``host:port`` and wait for a Dask scheduler's handshake, all within
    ``timeout`` seconds (Dask itself may wait far longer on a listener that never
    answers, and reads anything else that answers as a message length).

    Raises:
        InputError: nothing listens there, no answer in time, or not a Dask scheduler's.
    """
    deadline = time.monotonic() + timeout
    advice = "give the address of a running Dask scheduler, tcp://HOST:PORT"

    def fail(what: str) -> InputError:
        return InputError(f"{what}; {advice}", key="--scheduler")

    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except socket.gaierror as exc:
        raise fail(f"cannot find the host '{host}' ({exc.strerror or exc})") from None
    except TimeoutError:
        raise fail(f"no connection to {address} within {timeout:.0f} s") from None
    except OSError as exc:
        raise fail(f"cannot connect to {address} ({exc.strerror or exc})") from None
    with sock:
        head = b""
        try:
            while len(head) < 8:
                sock.settimeout(max(deadline - time.monotonic(), 0.001))
                chunk = sock.recv(8 - len(head))
                if not chunk:
                    raise fail(f"{address} closed the connection without the handshake a "
                               "Dask scheduler sends")
                head += chunk
        except TimeoutError:
            raise fail(f"{address} accepted the connection but sent no Dask handshake "
                       f"within {timeout:.0f} s (another kind of server, such as a "
                       "scheduler's dashboard?)") from None
        except OSError as exc:
            raise fail(f"cannot talk to {address} ({exc.strerror or exc})") from None
    (length,) = struct.unpack("<Q", head)
    if not 0 < length <= HANDSHAKE_MAX:
        raise fail(f"{address} answered, but not with a Dask scheduler's handshake "
                   "(another kind of server?)")


def _connect(text: str):
    """A Dask client of the scheduler at ``text`` (checked first: see
    :func:`probe_scheduler`)."""
    address, host, port = scheduler_address(text)
    try:
        from distributed import Client
    except ImportError:
        raise InputError("needs Dask distributed (pip install 'planner[cluster]')",
                         key="--scheduler") from None
    probe_scheduler(address, host, port)
    try:
        return Client(address, timeout=f"{CONNECT_TIMEOUT:.0f}s")
    except (OSError, TimeoutError, ValueError, MemoryError) as exc:
        raise InputError(f"cannot reach the Dask scheduler at {address} ({exc}); give the "
                         "address of a running Dask scheduler, tcp://HOST:PORT",
                         key="--scheduler") from None

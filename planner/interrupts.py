"""SIGINT and SIGTERM: turned into KeyboardInterrupt, and never lost inside CasADi.

A Python signal handler runs only when Python code runs, and an exception it raises
inside CasADi is not always seen again:

- inside a solver (IPOPT, FATROP), Python runs in CasADi's interrupt checks and in the
  iteration callback; the exception is caught there by CasADi or IPOPT and becomes a
  return status (``NonIpopt_Exception_Thrown``, ``User_Requested_Stop``), which would be
  reported as a solver failure (exit 3);
- in CasADi's Python bindings, an operator (``x + y``) asks its operands for their
  shape while choosing an overload; an exception raised there is cleared with the
  overload that failed, and the program goes on as if no signal had come.

So the signal is also *noted*, and acted on where it cannot be lost:

- :func:`catching` (``planner.cli``'s, for a whole command) installs the handler that
  notes a signal in :data:`received` and raises KeyboardInterrupt at the first;
- :func:`noted` holds the signals for the length of a native solve: ``stop()`` is called
  (IPOPT's iteration callback then asks IPOPT to stop at its next iteration), and
  however the block ends the previous handlers are back and the first signal is raised
  again (``signal.raise_signal``) for them to act on; without ``stop``, or at a second
  signal, the handler raises KeyboardInterrupt at once, to break out at CasADi's next
  check;
- :func:`check` raises KeyboardInterrupt when a signal was noted by :func:`catching`'s
  handler: the planner calls it before each solve and before it moves results into
  place, so that an interruption lost on the way still ends the command there.

Outside the main thread (where handlers cannot be set) :func:`catching` and
:func:`noted` do nothing.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)

# the signals caught by the handler of catching(), in order (emptied when its block ends)
received: list[int] = []


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def catching() -> Iterator[list[int]]:
    """Within the block, SIGINT and SIGTERM raise KeyboardInterrupt (the first one only:
    a second must not break off the cleaning up) and are noted in :data:`received`,
    which the block yields; the previous handlers are put back at its end."""
    received.clear()
    if not _in_main_thread():
        yield received
        return

    def handler(signum, frame):
        received.append(signum)
        if len(received) == 1:
            raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = {sig: signal.signal(sig, handler) for sig in SIGNALS}
    try:
        yield received
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        received.clear()  # acted on: later work in this process is not interrupted


def check() -> None:
    """Raise KeyboardInterrupt if a signal was caught (see :func:`catching`), even when
    the KeyboardInterrupt its handler raised was lost inside CasADi. Call it in the
    normal flow of the program only, not while unwinding (a ``finally`` or ``__exit__``),
    where it would break off the cleaning up."""
    if received:
        raise KeyboardInterrupt(signal.Signals(received[0]).name)


@contextlib.contextmanager
def noted(stop: Callable[[], None] | None = None) -> Iterator[list[int]]:
    """Within the block, note SIGINT and SIGTERM (and call ``stop``) instead of raising
    inside native code; raise the first noted signal again when the block ends. Yields
    the list of the signals noted so far. A signal caught before the block (and lost)
    raises KeyboardInterrupt on entry (:func:`check`)."""
    check()
    here: list[int] = []
    if not _in_main_thread():
        yield here
        return

    def handler(signum, frame):
        here.append(signum)
        if stop is not None and len(here) == 1:
            stop()
        else:  # nothing to stop the solver cleanly, or a second signal: break out
            raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = {}
    for sig in SIGNALS:
        old = signal.getsignal(sig)
        if callable(old):  # SIG_DFL ends the process anyway; SIG_IGN ignores it
            previous[sig] = signal.signal(sig, handler)
    try:
        yield here
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        if here:
            signal.raise_signal(here[0])
            check()  # (a handler that did not raise, and had caught one before)


__all__ = ["SIGNALS", "catching", "check", "noted", "received"]

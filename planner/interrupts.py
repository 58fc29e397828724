"""SIGINT and SIGTERM during a native solve (IPOPT, FATROP through CasADi): not lost.

A Python signal handler runs only when Python code runs. Inside a CasADi solver that is
in CasADi's own interrupt checks and in Python callbacks (the iteration callback); an
exception the handler raises there is caught by CasADi or IPOPT and becomes a return
status (``NonIpopt_Exception_Thrown``, ``User_Requested_Stop``): the interruption would
be reported as a solver failure (exit 3) instead of 130 / 143.

:func:`noted` holds the signals for the length of a solve: a signal whose handler is a
Python callable (``planner.cli``'s, or Python's own ``default_int_handler``) is noted
and ``stop()`` is called (IPOPT's iteration callback then asks IPOPT to stop at its next
iteration); without ``stop``, or at a second signal, the handler raises
KeyboardInterrupt to break out of the solver at CasADi's next check. However the block
ends, the previous handlers are put back and the first noted signal is raised again
(``signal.raise_signal``), so that its own handler does what it does (``planner.cli``'s
raises KeyboardInterrupt: exit 130 or 143). Outside the main thread (where handlers
cannot be set) the block does nothing.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Callable, Iterator

SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextlib.contextmanager
def noted(stop: Callable[[], None] | None = None) -> Iterator[list[int]]:
    """Within the block, note SIGINT and SIGTERM (and call ``stop``) instead of raising
    inside native code; raise the first noted signal again when the block ends. Yields
    the list of the signals noted so far."""
    received: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return

    def handler(signum, frame):
        received.append(signum)
        if stop is not None and len(received) == 1:
            stop()
        else:  # nothing to stop the solver cleanly, or a second signal: break out
            raise KeyboardInterrupt(signal.Signals(signum).name)

    previous = {}
    for sig in SIGNALS:
        old = signal.getsignal(sig)
        if callable(old):  # SIG_DFL ends the process anyway; SIG_IGN ignores it
            previous[sig] = signal.signal(sig, handler)
    try:
        yield received
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        if received:
            signal.raise_signal(received[0])


__all__ = ["SIGNALS", "noted"]

"""The live progress line of a solve, for a terminal.

A :class:`Progress` is the ``progress`` callback of :func:`planner.plan`: it receives a
dict per solver iteration (``iteration``, ``objective``, ``inf_pr`` (primal
infeasibility), ``inf_du`` (dual infeasibility), ``elapsed`` [s]; any may be missing)
and, on a terminal, redraws one line in place. Iterations of successive re-solves are
counted on from the previous total, and the time shown runs from the first call. When
the stream is not a terminal, or when quiet, it draws nothing; :meth:`Progress.summary`
gives a one-line summary of the last iteration. :meth:`Progress.note` shows what happens
before the first iteration (compiling kernels) with its running time, redrawn by a
small thread until the next iteration or ``note('')``.
"""

from __future__ import annotations

import os
import sys
import threading
import time
from typing import Any, TextIO


class Progress:
    """Show solver iterations on one line of ``stream``.

    Args:
        stream: where to draw (default: standard error).
        live: draw the live line; default: when ``stream`` is a terminal and not quiet.
        quiet: draw nothing.
        min_interval: least time between redraws [s] (the last state is always kept).
    """

    def __init__(self, stream: TextIO | None = None, *, live: bool | None = None,
                 quiet: bool = False, min_interval: float = 0.1) -> None:
        self.stream = stream if stream is not None else sys.stderr
        if live is None:
            live = _is_terminal(self.stream)
        self.live = bool(live) and not quiet
        if self.live:
            self.stream = _own_copy(self.stream)
        self.min_interval = min_interval
        self.last: dict[str, Any] = {}
        self.calls = 0
        self._drawn_at = -1e9
        self._width = 0
        self._started = time.monotonic()
        self._offset = 0
        self._last_raw: int | None = None
        self._lock = threading.Lock()
        self._ticker: threading.Event | None = None

    def note(self, text: str) -> None:
        """Show ``text`` with its running time until the next iteration; '' ends it."""
        if self._ticker is not None:
            self._ticker.set()
            self._ticker = None
        if not self.live or not text:
            return
        stop = self._ticker = threading.Event()
        began = time.monotonic()

        def tick() -> None:
            while True:
                self._draw(f"{text}: {time.monotonic() - began:.0f} s", unless=stop)
                if stop.wait(0.5):
                    return

        threading.Thread(target=tick, daemon=True).start()

    def __call__(self, info: dict[str, Any]) -> None:
        if self._ticker is not None:
            self.note("")
        self.calls += 1
        info = dict(info)
        it = info.get("iteration")
        if it is not None:  # a re-solve counts from 0 again: show the running total
            if self._last_raw is not None and it < self._last_raw:
                self._offset += self._last_raw + 1
            self._last_raw = it
            info["iteration"] = it + self._offset
        info.pop("elapsed", None)  # a solver's own clock restarts with each re-solve
        self.last = info
        if not self.live:
            return
        now = time.monotonic()
        if now - self._drawn_at < self.min_interval:
            return
        self._drawn_at = now
        self._draw(format_line(self.last, now - self._started))

    def _draw(self, text: str, unless: threading.Event | None = None) -> None:
        with self._lock:
            if unless is not None and unless.is_set():
                return
            pad = max(0, self._width - len(text))
            self.stream.write("\r" + text + " " * pad)
            self.stream.flush()
            self._width = len(text)

    def finish(self) -> None:
        """Erase the live line (call before printing anything else)."""
        self.note("")
        with self._lock:
            if self.live and self._width:
                self.stream.write("\r" + " " * self._width + "\r")
                self.stream.flush()
                self._width = 0

    def summary(self) -> str:
        """'N iterations, objective X, ... in T s' from the last report, or ''."""
        if not self.last:
            return ""
        return format_line(self.last, time.monotonic() - self._started)


def _own_copy(stream: TextIO) -> TextIO:
    """A stream on a duplicate of ``stream``'s file descriptor, so that the live line
    still reaches the terminal while the solver's own output is captured (file
    descriptors 1 and 2 redirected, see :func:`planner.collocation.ipopt.run`)."""
    try:
        fd = os.dup(stream.fileno())
    except (AttributeError, OSError, ValueError):  # not backed by a file descriptor
        return stream
    return os.fdopen(fd, "w", encoding=getattr(stream, "encoding", None) or "utf-8",
                     errors="replace", closefd=True)


def format_line(info: dict[str, Any], elapsed: float | None = None) -> str:
    """One line: iteration, objective, primal and dual infeasibility, elapsed time."""
    parts = []
    if info.get("iteration") is not None:
        parts.append(f"iter {int(info['iteration']):>4}")
    if info.get("objective") is not None:
        parts.append(f"objective {float(info['objective']):.6g}")
    if info.get("inf_pr") is not None:
        parts.append(f"inf_pr {float(info['inf_pr']):.2e}")
    if info.get("inf_du") is not None:
        parts.append(f"inf_du {float(info['inf_du']):.2e}")
    seconds = info.get("elapsed", elapsed)
    if seconds is not None:
        parts.append(f"{float(seconds):.2f} s")
    return "  ".join(parts)


def _is_terminal(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False


__all__ = ["Progress", "format_line"]

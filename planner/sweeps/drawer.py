"""Drawing ``sweep.png`` in a process forked at the sweep's start.

Drawn by the sweep's own process, the picture's matplotlib import (about 0.5 to 0.7 s
of CPU) and its drawing (0.15 to 0.2 s) come after the last case. :func:`start_drawer`,
called as soon as the sweep file is read (before the worker processes start, while this
process runs no other thread), forks a child that waits: :meth:`Drawer.prepare`, called
when the cases are about to run, has it import matplotlib then, on a core the workers
leave or beside them; :meth:`Drawer.draw` hands it the table's rows once every case is
done, and it writes ``sweep.png``, the same bytes as
:func:`planner.sweeps.figure.write_figure` in this process. The child inherits the
sweep through the fork; only the rows and the file name travel through a pipe, and only
the child's failure comes back (re-raised by :meth:`planner.export.background.Job.wait`).
(A first picture drawn beforehand from made-up rows, thrown away, was tried: it made the
real one no faster.)

Where forking is not possible or not safe (see
:func:`planner.export.background.can_fork`), :func:`start_drawer` returns None and the
sweep's process draws the picture itself.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import pickle
import select
import signal
from pathlib import Path
from typing import Any

from planner.export import background
from planner.sweeps.spec import Sweep

# what drawing sweep.png imports (the figure and its canvas, not pyplot)
IMPORTS = ("matplotlib.figure", "matplotlib.backends.backend_agg")
_PREPARE, _DRAW = b"p", b"d"
# [s] between the waiting child's checks that the sweep's process is still there (the
# worker processes forked after it hold its pipe too: no end-of-file when it dies)
PARENT_CHECK = 1.0


class Drawer:
    """A forked child waiting to draw a sweep's picture (see :func:`start_drawer`)."""

    def __init__(self, pid: int, job_fd: int, done_fd: int) -> None:
        self._pid, self._job_fd, self._done_fd = pid, job_fd, done_fd
        self._prepared = False

    def prepare(self) -> None:
        """Have the child import matplotlib now (once)."""
        if not self._prepared and self._job_fd >= 0:
            self._prepared = True
            with contextlib.suppress(OSError):  # a child that is gone: draw() says so
                os.write(self._job_fd, _PREPARE)

    def draw(self, rows: list[dict[str, Any]], path: str | Path) -> background.Job:
        """Have the child draw ``rows`` (parsed table rows) into ``path``; returns at once
        with the child's :class:`~planner.export.background.Job`."""
        data = _DRAW + pickle.dumps((rows, str(path)), protocol=pickle.HIGHEST_PROTOCOL)
        try:
            with os.fdopen(self._job_fd, "wb") as f:
                f.write(data)
        except BrokenPipeError:  # the child is gone: its status is the Job's error
            pass
        self._job_fd = -1
        pid, self._pid = self._pid, -1
        return background.Job(pid, self._done_fd, None)

    def close(self) -> None:
        """Stop a child that was given nothing to draw (wrong input, Ctrl-C, a sweep
        without a picture): at once, even in the middle of its import."""
        if self._pid > 0:
            with contextlib.suppress(ProcessLookupError):
                os.kill(self._pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError):
                os.waitpid(self._pid, 0)
            self._pid = -1
            for fd in (self._job_fd, self._done_fd):
                with contextlib.suppress(OSError):
                    os.close(fd)
            self._job_fd = -1


def start_drawer(sweep: Sweep) -> Drawer | None:
    """Fork the child that will draw ``sweep``'s picture, or None when forking is not
    possible here."""
    if not background.can_fork():
        return None
    # SIGTERM at its default: the parent stops the child itself
    pid, job_w, done_r = background.fork_waiting_child(
        lambda job_fd, done_fd: _child(sweep, job_fd, done_fd), default_sigterm=True)
    return Drawer(pid, job_w, done_r)


def _child(sweep: Sweep, job_fd: int, done_fd: int) -> None:
    code = 0
    parent = os.getppid()
    try:
        while True:
            ready, _, _ = select.select([job_fd], [], [], PARENT_CHECK)
            if not ready:
                if os.getppid() != parent:  # the sweep's process was killed
                    break
                continue
            kind = os.read(job_fd, 1)
            if kind == _PREPARE:
                with contextlib.suppress(Exception):  # the drawing says what is wrong
                    prepare()
                continue
            if kind == _DRAW:
                with os.fdopen(job_fd, "rb") as f:
                    rows, path = pickle.load(f)
                try:
                    from planner.sweeps.figure import write_figure

                    write_figure(sweep, rows, Path(path))
                except BaseException as exc:  # noqa: BLE001 - every failure goes to the parent
                    code = 1
                    with os.fdopen(done_fd, "wb") as out:
                        out.write(background.pickled_error(exc))
            break  # drawn, or the parent closed the pipe: nothing to draw
    except BaseException:  # noqa: BLE001 - a broken pipe: the parent sees the status
        code = 2
    finally:
        os._exit(code)


def prepare() -> None:
    """Import what drawing a sweep's picture needs; a failure is left to the drawing to
    report."""
    for name in IMPORTS:
        try:
            importlib.import_module(name)
        except ImportError:
            return


__all__ = ["Drawer", "prepare", "start_drawer"]

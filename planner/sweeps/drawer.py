"""Drawing ``sweep.png`` in a process forked at the sweep's start.

Matplotlib's import and a process's first drawing cost more than the drawings after it
(its fonts, its text layout): on the reference sweep about 0.6 s of CPU for the import
and 0.5 s for a first picture against 0.3 s for the next. Drawn by the sweep's own
process they come after the last case, when nothing else is left to run.
:func:`start_drawer`, called as soon as the sweep file is read (before the worker
processes start, while this process runs no other thread), forks a child that waits:
:meth:`Drawer.prepare`, called when the cases are about to run, has it import
matplotlib and draw a picture of the same kind from made-up rows into memory (thrown
away) on a core the workers leave or beside them; :meth:`Drawer.draw` hands it the
table's rows once every case is done, and it writes ``sweep.png``, the same bytes as
:func:`planner.sweeps.figure.write_figure` in this process. The child inherits the
sweep through the fork; only the rows and the file name travel through a pipe, and only
the child's failure comes back (re-raised by :meth:`planner.export.background.Job.wait`).

Where forking is not possible or not safe (see
:func:`planner.export.background.can_fork`), :func:`start_drawer` returns None and the
sweep's process draws the picture itself.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import os
import pickle
import signal
from pathlib import Path
from typing import Any

from planner.export import background
from planner.sweeps.spec import Sweep

# what drawing sweep.png imports (the figure and its canvas, not pyplot)
IMPORTS = ("matplotlib.figure", "matplotlib.backends.backend_agg")
_PREPARE, _DRAW = b"p", b"d"
SAMPLE_CASES = 4  # made-up rows of the first picture (thrown away)


class Drawer:
    """A forked child waiting to draw a sweep's picture (see :func:`start_drawer`)."""

    def __init__(self, pid: int, job_fd: int, done_fd: int) -> None:
        self._pid, self._job_fd, self._done_fd = pid, job_fd, done_fd
        self._prepared = False

    def prepare(self) -> None:
        """Have the child import matplotlib and draw its first picture now (once)."""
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
    job_r, job_w = os.pipe()
    done_r, done_w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns
        os.close(job_w)
        os.close(done_r)
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
        signal.signal(signal.SIGTERM, signal.SIG_DFL)  # and stops the child itself
        _child(sweep, job_r, done_w)
    os.close(job_r)
    os.close(done_w)
    return Drawer(pid, job_w, done_r)


def _child(sweep: Sweep, job_fd: int, done_fd: int) -> None:
    code = 0
    try:
        with os.fdopen(job_fd, "rb") as f:
            while True:
                kind = f.read(1)
                if kind == _PREPARE:
                    prepare(sweep)
                    continue
                if kind == _DRAW:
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


def prepare(sweep: Sweep) -> None:
    """Import what drawing ``sweep``'s picture needs and draw a picture of its kind from
    made-up rows, thrown away; any failure is left to the real drawing to report."""
    try:
        for name in IMPORTS:
            importlib.import_module(name)
        from planner.sweeps.figure import write_figure

        write_figure(sweep, sample_rows(sweep), io.BytesIO())
    except Exception:  # noqa: BLE001 - the real drawing says what is wrong
        return


def sample_rows(sweep: Sweep) -> list[dict[str, Any]]:
    """Parsed table rows of the sweep's first cases with made-up results, one of them
    failed (so that every element of the picture is drawn once)."""
    from planner.sweeps.table import columns, format_row, parse_row
    from planner.sweeps.worker import failed_row

    header = columns(sweep.keys)
    rows = []
    for i in range(min(SAMPLE_CASES, sweep.size)):
        row = failed_row("failed", "made up")
        if i:
            row.update(success=True, status="solved", duration=1.0 + 0.1 * i,
                       effort_integral=0.5 + 0.05 * i, worst_usage=1.0, solve_time=0.1)
        rows.append(parse_row(header, format_row(i, sweep.case(i).value_texts(), row)))
    return rows


__all__ = ["Drawer", "prepare", "sample_rows", "start_drawer"]

"""Run one function in a forked child process while the caller goes on with other work.

Used for work that needs no result but a file (drawing ``report.png``): the child inherits
the caller's memory (no pickling of the arguments), does the work and reports only
whether it failed. :meth:`Job.wait` re-raises the child's exception in the caller.
Where forking is not possible or not safe (no ``os.fork``, other Python threads running,
``PLANNER_NO_FORK=1``), the function runs at once in the caller instead.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import threading
import traceback
from collections.abc import Callable
from typing import Any


def can_fork() -> bool:
    """Whether :func:`start` will fork: a single-threaded process on a POSIX system."""
    return (hasattr(os, "fork") and threading.active_count() == 1
            and os.environ.get("PLANNER_NO_FORK", "") not in ("1", "true", "yes"))


class Job:
    """A function running in a child process (or already run in this one)."""

    def __init__(self, pid: int | None, read_fd: int | None, error: BaseException | None):
        self._pid, self._fd, self._error = pid, read_fd, error

    def wait(self) -> None:
        """Wait for the child to end; re-raise the exception it raised, if any."""
        if self._pid is not None:
            with os.fdopen(self._fd, "rb") as f:
                data = f.read()
            _, status = os.waitpid(self._pid, 0)
            self._pid = None
            if data:
                try:
                    self._error = pickle.loads(data)
                except Exception as exc:  # an exception class that does not unpickle
                    self._error = RuntimeError(f"the background process failed ({exc})")
            elif status != 0:
                self._error = RuntimeError(f"the background process ended with status {status}")
        if self._error is not None:
            error, self._error = self._error, None
            raise error


def pickled_error(exc: BaseException) -> bytes:
    """``exc`` pickled for the parent (its text in a RuntimeError if it does not pickle)."""
    try:
        return pickle.dumps(exc)
    except Exception:
        return pickle.dumps(RuntimeError("".join(
            traceback.format_exception_only(type(exc), exc)).strip()))


def fork_waiting_child(child: Callable[[int, int], None], *,
                       default_sigterm: bool = False) -> tuple[int, int, int]:
    """Fork a child that waits for work from the caller: ``child(job_fd, done_fd)`` runs
    in it (and must end it with ``os._exit``), reading its work from ``job_fd`` and
    writing a failure to ``done_fd``; SIGINT is ignored there (the caller handles Ctrl-C)
    and, with ``default_sigterm``, SIGTERM ends it as in a fresh process. Returns
    (the child's pid, the caller's end of the job pipe, its end of the done pipe)."""
    job_r, job_w = os.pipe()
    done_r, done_w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns
        os.close(job_w)
        os.close(done_r)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if default_sigterm:
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
        try:
            child(job_r, done_w)
        finally:
            os._exit(2)  # only reached when ``child`` returns or raises
    os.close(job_r)
    os.close(done_w)
    return pid, job_w, done_r


def start(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Job:
    """Run ``fn(*args, **kwargs)`` in a forked child; returns at once with its :class:`Job`.

    The child writes nothing to the caller's stdout/stderr buffers and ends with
    ``os._exit`` (no atexit handlers, no flushing of inherited buffers).
    """
    if not can_fork():
        try:
            fn(*args, **kwargs)
        except Exception as exc:  # re-raised by wait(), as a child's would be
            return Job(None, None, exc)
        return Job(None, None, None)
    sys.stdout.flush()
    sys.stderr.flush()
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child
        code = 0
        try:
            os.close(read_fd)
            try:
                fn(*args, **kwargs)
            except BaseException as exc:  # noqa: BLE001 - every failure goes to the parent
                code = 1
                with os.fdopen(write_fd, "wb") as f:
                    f.write(pickled_error(exc))
        finally:
            os._exit(code)
    os.close(write_fd)
    return Job(pid, read_fd, None)


__all__ = ["Job", "can_fork", "fork_waiting_child", "pickled_error", "start"]

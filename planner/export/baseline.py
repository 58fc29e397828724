"""The TOPPRA baseline of a minimum-time plan, computed in a forked child while the plan
solves.

The baseline (:func:`planner.planning.compute_baseline`) retimes the straight joint line
from the start to the plan's final positions with TOPPRA, and ``trajectory.json`` holds
it. TOPPRA and scipy's interpolation, which it imports, cost more than the plan of the
reference problem, and the plan itself needs neither. When the goal is a joint target,
its final positions are known before the solve (the plan ends exactly there), so
:func:`start_baseline`, called once the problem is loaded, forks a child that imports
them and computes the baseline on the machine's other core while the caller solves;
:meth:`EarlyBaseline.finish` takes the child's result for the plan when the plan ends
where the child's line does, and computes the baseline in the caller otherwise (a tool
goal, a failed child). The numbers are the same either way: the same function on the
same inputs, in a copy of the same process.

Where forking is not possible or not safe (see :func:`planner.export.background.can_fork`),
:func:`start_baseline` returns None and the caller computes the baseline after the plan,
as :func:`planner.plan` does.
"""

from __future__ import annotations

import os
import pickle
import signal
import sys
import time
from typing import Any

import numpy as np

from planner.export import background
from planner.planning import (
    compute_baseline,
    planned_final,
    straight_line_baseline,
    wants_baseline,
    with_ratio,
)
from planner.problem import JointTarget, Problem, reached_at_rest
from planner.result import PlanResult


class EarlyBaseline:
    """A forked child computing the baseline to ``q_final`` (see :func:`start_baseline`)."""

    def __init__(self, pid: int, read_fd: int, q_final: np.ndarray) -> None:
        self._pid, self._fd, self.q_final = pid, read_fd, q_final

    def finish(self, result: PlanResult) -> dict[str, Any]:
        """The baseline of the successful plan ``result``, with its 'ratio' and 'time'
        (how long the caller waited for it [s]); 'background_time', the child's own
        wall time [s], when the child's is used."""
        started = time.perf_counter()
        outcome = self._collect()
        if outcome is not None and np.array_equal(planned_final(result), self.q_final):
            out, spent = outcome
            with_ratio(out, result)
            out["time"] = time.perf_counter() - started
            out["background_time"] = spent
            return out
        out = compute_baseline(result)
        out["time"] = time.perf_counter() - started
        return out

    def close(self) -> None:
        """Stop the child if it still runs (a failed or interrupted plan)."""
        if self._pid > 0:
            try:
                os.kill(self._pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self._reap()

    def _collect(self) -> tuple[dict[str, Any], float] | None:
        """The child's (baseline, wall time), or None when it failed."""
        if self._pid <= 0:
            return None
        with os.fdopen(self._fd, "rb") as f:
            data = f.read()
        self._fd = -1
        self._reap()
        try:
            kind, *rest = pickle.loads(data)
        except Exception:  # an empty or cut pipe: the child died
            return None
        return (rest[0], rest[1]) if kind == "ok" else None

    def _reap(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1
        try:
            os.waitpid(self._pid, 0)
        except ChildProcessError:
            pass
        self._pid = -1


def start_baseline(problem: Problem) -> EarlyBaseline | None:
    """Fork the child computing ``problem``'s baseline, or None when it cannot start
    now: no baseline for this problem, a goal that is not a joint target at rest, or no
    fork here."""
    if not (wants_baseline(problem) and isinstance(problem.goal, JointTarget)
            and reached_at_rest(problem.start) and reached_at_rest(problem.goal)
            and background.can_fork()):
        return None
    limits = problem.limits
    q_final = np.clip(np.asarray(problem.goal.positions, float), limits.lower, limits.upper)
    sys.stdout.flush()
    sys.stderr.flush()
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: never returns
        os.close(read_fd)
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C
        _child(problem, q_final, write_fd)
    os.close(write_fd)
    return EarlyBaseline(pid, read_fd, q_final)


def _child(problem: Problem, q_final: np.ndarray, write_fd: int) -> None:
    try:
        started = time.perf_counter()
        try:
            out = straight_line_baseline(problem, q_final)
            data = pickle.dumps(("ok", out, time.perf_counter() - started))
        except BaseException as exc:  # noqa: BLE001 - the parent computes it itself
            data = pickle.dumps(("failed", repr(exc)))
        with os.fdopen(write_fd, "wb") as f:
            f.write(data)
    finally:
        os._exit(0)


__all__ = ["EarlyBaseline", "start_baseline"]

"""The jerk-limited timing of a fixed path behind ``planner.plan`` (``method: retime``
with a jerk or effort-rate limit in force).

:class:`JerkSolve` is its method object (a :class:`~planner.solve.MethodSolve`). It
builds the path and one :class:`~planner.retime.jerk.timing.JerkTiming` (TOPPRA's seed
and the NLP), solves it under the limits in force times its own factors, checks the
result between points with the one check of every method
(:func:`planner.check.check_and_resolve`, 41 samples per interval), lowers a factor
where that check finds an excess and solves again warm, and returns a
:class:`~planner.result.PlanResult` with the common verification record. What it cannot
plan is refused by the method registry (:func:`planner.methods.jerk_retime_refusals`)
before it runs. (The collocation plans jerk and effort-rate limits in its one
transcription: :mod:`planner.constraints`.)
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from planner.check import MARGIN, Check, kind
from planner.constraints import joint_limit_constraints
from planner.problem import Problem
from planner.result import PlanResult, Status, exported_position_usage, verification_record
from planner.retime.jerk.margins import MARGIN as ROUND_OFF
from planner.solve import MethodSolve
from planner.trajectory import Trajectory

# the bounds handed to the timing: the joint limits TOPPRA is given, then the rates
KINDS = (*(c.name for c in joint_limit_constraints() if c.timed), "jerk", "effort_rate")
MAX_RESOLVES = 6


class JerkSolve(MethodSolve):
    """One jerk-limited timing of ``problem``'s fixed path.

    Attributes:
        factors: kind -> (n,) fractions of the limits in force handed to the timing
            (``1 - ROUND_OFF`` until the check between points tightens one).
        timing: the :class:`~planner.retime.jerk.timing.JerkTiming` (after
            :meth:`prepare`).
        failure: why the last step failed, '' while none did.
    """

    max_resolves = MAX_RESOLVES

    def __init__(self, problem: Problem, *,
                 progress: Callable[[dict], None] | None = None) -> None:
        super().__init__(problem, progress)
        self.robot = problem.robot
        self.factors = {k: np.full(self.limits.n, 1.0 - ROUND_OFF) for k in KINDS}
        self.failure = ""
        self.timing = None
        self.path = None
        self.usage = None
        self._trajectory: Trajectory | None = None
        self._started = time.perf_counter()

    @property
    def trajectory(self) -> Trajectory | None:
        return self._trajectory

    def prepare(self) -> bool:
        """The path (its range and clearance certified first) and the timing's seed and
        NLP; False (with :attr:`failure`) when no timing can help."""
        from planner.constraints import active
        from planner.retime.jerk.timing import JerkTiming
        from planner.retime.path import build_path

        p, lim = self.problem, self.limits
        waypoints = [np.ravel(np.asarray(w, float))
                     for w in (p.start.positions, *p.path, p.goal.positions)]
        self.path, notes = build_path(waypoints, lim, self.robot.joint_names)
        self.notes += notes
        for c in active(p, joints=True, every=True):  # what the geometry alone breaks:
            self.failure = self.failure or c.path_failure(p, self.path)  # range, clearance
        if not self.failure:
            jerk = np.full(lim.n, np.inf) if lim.jerk is None else lim.jerk
            self.timing = JerkTiming(self.robot, self.path, lim.lower, lim.upper,
                                     lim.velocity, lim.acceleration, lim.effort, jerk,
                                     lim.effort_rate, gridpoints=p.retime.gridpoints)
            self.failure = self.timing.failure
        self.build_time = time.perf_counter() - self._started
        return not self.failure

    def first_solve(self) -> bool:
        """One solve under the current factors (warm from the last); False (with
        :attr:`failure`) when it found none."""
        factors = {k: self.factors[k] for k in self.timing.bounds}
        checked = self.timing.solve(factors)
        if checked is None:
            self.failure, self._trajectory = self.timing.failure, None
            return False
        self._trajectory, *self.usage = checked
        if self.progress is not None:
            self.progress({"iteration": self.timing.iterations,
                           "objective": self._trajectory.duration,
                           "elapsed": time.perf_counter() - self._started})
        return True

    def tighten(self, check: Check) -> str:
        """Lower each bound the check found exceeded, by the kind's rule."""
        what = []
        for name in KINDS:
            if name not in check.window:
                continue
            over = check.over(name).any(axis=0)
            if np.any(over):
                f = self.factors[name]
                f[over] = kind(name).tightened(f[over], check.per_item(name)[over], MARGIN)
                what += [f"the {name} limit of {self.robot.joint_names[j]}"
                         for j in np.flatnonzero(over)]
        return ", ".join(what)

    def outcome(self, refinement, solve_time: float) -> PlanResult:
        p, timing = self.problem, self.timing
        common = dict(problem=p, method=p.method,
                      iterations=0 if timing is None else timing.iterations,
                      build_time=self.build_time, solve_time=solve_time, scheme="jerk_retime",
                      intervals=None if timing is None else timing.N,
                      solver_status="" if timing is None else timing.status)
        if refinement is None or refinement.solve_failed:
            limited = timing is not None and timing.status == "Maximum_Iterations_Exceeded"
            return PlanResult(success=False,
                              status=Status.ITERATION_LIMIT if limited else Status.INFEASIBLE,
                              message=self.failure, notes=self.notes, **common)
        check, traj = refinement.check, self.trajectory
        stats = timing.stats(traj, *self.usage, [])
        # positions are checked on the rows the files will hold too, with tolerance 0
        exported = exported_position_usage(traj, p.limits.lower, p.limits.upper,
                                           p.output_rate)
        record = verification_record(check, refinement.resolves,
                                     exported_position_usage=exported)
        common.update(trajectory=traj, objective=traj.duration,
                      limit_usage=check.limit_usage(), verification=record,
                      notes=self.notes + [f"TOPPRA's seed: {stats.toppra_duration:.6g} s"]
                      + refinement.notes)
        if not refinement.passed:
            return PlanResult(success=False, status=Status.LIMITS_BETWEEN_POINTS,
                              message=(f"the jerk-limited timing still exceeds a limit "
                                       f"between points ({check.describe()}); more "
                                       "intervals may help"), **common)
        if not record["passed"]:
            return PlanResult(success=False, status=Status.LIMITS_BETWEEN_POINTS,
                              message=(f"a joint position leaves its range on the exported "
                                       f"rows (worst usage {exported:.9f}, tolerance 0)"),
                              **common)
        if p.duration is not None and traj.duration > p.duration:
            return PlanResult(success=False, status=Status.INFEASIBLE,
                              message=(f"the fastest jerk-limited timing takes "
                                       f"{traj.duration:.6g} s, more than the duration bound "
                                       f"{p.duration:.6g} s"), **common)
        return PlanResult(success=True, status=Status.SOLVED,
                          message=(f"jerk-limited timing of the path: {traj.duration:.6g} s "
                                   f"({timing.N} intervals)"), **common)


__all__ = ["JerkSolve"]

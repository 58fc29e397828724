"""The jerk-limited timing of a fixed path behind ``planner.plan`` (``method: retime``
with a jerk or effort-rate limit in force): :func:`~planner.retime.jerk.timing.retime_jerk`.

:class:`JerkSolve` is its method object. It hands the library function the limits in
force times its own factors, checks the result between points with the one check of
every method (:func:`planner.check.check_and_resolve`), lowers a factor where that check
finds an excess, and returns a :class:`~planner.result.PlanResult` with the common
verification record. What it cannot plan is refused by the method registry
(:func:`planner.methods.jerk_retime_refusals`) before it runs. (The collocation plans
jerk and effort-rate limits in its one transcription: :mod:`planner.constraints`.)
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from planner.check import MARGIN, Check, check_and_resolve, kind
from planner.errors import NoSolutionError
from planner.problem import Problem
from planner.result import PlanResult, Status, exported_position_usage, verification_record
from planner.trajectory import Trajectory

KINDS = ("velocity", "acceleration", "effort", "jerk", "effort_rate")  # bounds handed over
MAX_RESOLVES = 2  # the library functions check their own dense grid first


class JerkSolve:
    """One jerk-limited timing of ``problem``'s fixed path.

    Attributes:
        limits: the limits in force; ``factors``: kind -> (n,) fractions handed to the
            library function (1 until the check between points tightens one).
        stats: the last solve's statistics (``JerkRetimeStats``).
        failure: why the last solve failed, '' while none did.
    """

    def __init__(self, problem: Problem, *,
                 progress: Callable[[dict], None] | None = None) -> None:
        self.problem = problem
        self.robot = problem.robot
        self.limits = problem.limits
        self.progress = progress
        n = self.limits.n
        self.factors = {k: np.ones(n) for k in KINDS}
        self.stats = None
        self.failure = ""
        self.solves = 0
        self.iterations = 0
        self.build_time = 0.0
        self._trajectory: Trajectory | None = None
        self._started = time.perf_counter()
        self.path = None

    def _bounds(self) -> dict[str, np.ndarray | None]:
        lim, f = self.limits, self.factors
        out = {"velocity": lim.velocity * f["velocity"],
               "acceleration": lim.acceleration * f["acceleration"],
               "effort": lim.effort * f["effort"]}
        out["jerk"] = (np.full(lim.n, np.inf) if lim.jerk is None else lim.jerk * f["jerk"])
        out["effort_rate"] = (None if lim.effort_rate is None
                              else lim.effort_rate * f["effort_rate"])
        return out

    def attempt(self) -> bool:
        """One call of the library function under the current bounds; False (with
        :attr:`failure`) when it found no solution."""
        from planner.retime.jerk.timing import retime_jerk

        p, b, lim = self.problem, self._bounds(), self.limits
        try:
            traj, stats = retime_jerk(self.robot, self.path, lim.lower, lim.upper,
                                      b["velocity"], b["acceleration"], b["effort"],
                                      b["jerk"], b["effort_rate"],
                                      gridpoints=p.retime.gridpoints)
        except NoSolutionError as exc:
            self.failure = str(exc)
            self._trajectory = None
            return False
        finally:
            self.solves += 1
        self.stats, self._trajectory = stats, traj
        self.iterations += stats.iterations
        if self.progress is not None:
            self.progress({"iteration": self.iterations, "objective": traj.duration,
                           "elapsed": time.perf_counter() - self._started})
        return True

    # -- what the check between points calls ----------------------------------------
    @property
    def trajectory(self) -> Trajectory | None:
        return self._trajectory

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

    def resolve(self) -> bool:
        return self.attempt()

    # -- the outcome ----------------------------------------------------------------
    def run(self) -> PlanResult:
        """Solve, check between points (tighten and re-solve while it fails): the
        result, solved or not."""
        from planner.retime.path import build_path, position_range_failure

        p = self.problem
        scheme = "jerk_retime"
        waypoints = [np.ravel(np.asarray(w, float))
                     for w in (p.start.positions, *p.path, p.goal.positions)]
        self.path, notes = build_path(waypoints, self.limits, self.robot.joint_names)
        self.failure = position_range_failure(self.path, self.limits, self.robot.joint_names)
        if not self.failure and p.obstacles:  # the fixed path is certified clear first
            from planner.retime.clearance import path_clearance_failure

            self.failure = path_clearance_failure(p, self.path)
        self.build_time = time.perf_counter() - self._started
        refinement = None
        if not self.failure and self.attempt():
            refinement = check_and_resolve(self, MAX_RESOLVES)
        solve_time = time.perf_counter() - self._started - self.build_time
        intervals = None if self.stats is None else self.stats.intervals
        common = dict(problem=p, method=p.method, iterations=self.iterations,
                      build_time=self.build_time, solve_time=solve_time, scheme=scheme,
                      intervals=intervals,
                      solver_status="" if self.stats is None else self.stats.status)
        if refinement is None or refinement.solve_failed:
            limited = "Maximum_Iterations_Exceeded" in self.failure
            return PlanResult(success=False,
                              status=Status.ITERATION_LIMIT if limited else Status.INFEASIBLE,
                              message=self.failure, notes=notes, **common)
        check, traj = refinement.check, self.trajectory
        notes += list(self.stats.notes) + refinement.notes
        objective = getattr(self.stats, "objective", None)
        # positions are checked on the rows the files will hold too, with tolerance 0
        exported = exported_position_usage(traj, p.limits.lower, p.limits.upper,
                                           p.output_rate)
        record = verification_record(check, refinement.resolves,
                                     exported_position_usage=exported)
        common.update(trajectory=traj, objective=traj.duration if objective is None
                      else objective,
                      limit_usage=check.limit_usage(),
                      verification=record,
                      notes=notes,
                      target_times=tuple(getattr(self.stats, "target_times", ())))
        if not refinement.passed:
            return PlanResult(success=False, status=Status.LIMITS_BETWEEN_POINTS,
                              message=(f"the jerk-limited plan still exceeds a limit between "
                                       f"points ({check.describe()}); more intervals may "
                                       "help"), **common)
        if not record["passed"]:
            return PlanResult(success=False, status=Status.LIMITS_BETWEEN_POINTS,
                              message=(f"a joint position leaves its range on the exported "
                                       f"rows (worst usage {exported:.9f}, tolerance 0)"),
                              **common)
        if p.duration is not None and traj.duration > p.duration:
            return PlanResult(success=False, status=Status.INFEASIBLE,
                              message=(f"the fastest jerk-limited motion takes "
                                       f"{traj.duration:.6g} s, more than the duration bound "
                                       f"{p.duration:.6g} s"), **common)
        return PlanResult(success=True, status=Status.SOLVED,
                          message=(f"jerk-limited timing of the path: {traj.duration:.6g} s "
                                   f"({intervals} intervals)"), **common)


__all__ = ["JerkSolve"]

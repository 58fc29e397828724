"""The jerk-limited methods behind ``planner.plan``: a problem with a jerk or effort-rate
limit is planned by :func:`~planner.jerk.collocation.plan_jerk` (``method:
collocation``) or :func:`~planner.jerk.retime.retime_jerk` (``method: retime``).

:class:`JerkSolve` is the method object of both. It hands the library function the
limits in force times its own factors, checks the result between points with the one
check of every method (:func:`planner.check.check_and_resolve`, which now has the jerk
and effort-rate kinds), lowers a factor where that check finds an excess, and returns a
:class:`~planner.result.PlanResult` with the common verification record. What the
jerk-limited methods cannot plan is an :class:`~planner.errors.InputError` naming the
key (:func:`unsupported`), never a silent change of the problem.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from planner.check import MARGIN, Check, check_and_resolve, kind
from planner.errors import InputError, NoSolutionError
from planner.problem import Problem, ToolTarget
from planner.result import PlanResult, Status, exported_position_usage, verification_record
from planner.trajectory import Trajectory

KINDS = ("velocity", "acceleration", "effort", "jerk", "effort_rate")  # bounds handed over
MAX_RESOLVES = 2  # the library functions check their own dense grid first


def _at_rest(target) -> bool:
    return all(v is None or not np.any(v) for v in (target.velocities,
                                                     getattr(target, "accelerations", None)))


def unsupported(problem: Problem) -> tuple[str, str] | None:
    """(key, sentence) of the first part of ``problem`` the jerk-limited methods cannot
    plan, or None."""
    why = "with a jerk or effort-rate limit"
    if problem.method == "retime" and problem.objective.kind != "minimum_time":
        return "objective", (f"{why}, method retime computes the minimum-time timing; the "
                             f"objective must be minimum_time, not {problem.objective.kind}")
    if isinstance(problem.goal, ToolTarget) and problem.method == "retime":
        return "goal", f"{why}, a retimed path needs a joint-space goal (positions)"
    for i, point in enumerate(problem.via):
        if not isinstance(point, ToolTarget) and point.velocities is not None:
            return f"via[{i}].velocities", (f"{why}, velocities at via points are free; "
                                            "giving them is not supported")
        if not isinstance(point, ToolTarget) and point.accelerations is not None:
            return f"via[{i}].accelerations", (f"{why}, accelerations at via points are "
                                               "free; giving them is not supported")
    if problem.method == "retime":
        for name, target in (("start", problem.start), ("goal", problem.goal)):
            if not _at_rest(target):
                return f"{name}.velocities", (f"{why}, a retimed path starts and ends at rest "
                                              "with zero acceleration")
        if problem.retime.start_speed or problem.retime.end_speed:
            return "retime.start_speed", f"{why}, the retimed path starts and ends at rest"
    elif problem.limits.jerk is None or not np.all(np.isfinite(problem.limits.jerk)):
        return "limits.jerk", (f"{why}, method collocation needs a jerk limit for every "
                               "joint (the jerk is its control)")
    return None


class JerkSolve:
    """One jerk-limited plan of ``problem`` (``method`` collocation or retime).

    Attributes:
        limits: the limits in force; ``factors``: kind -> (n,) fractions handed to the
            library function (1 until the check between points tightens one).
        stats: the last solve's statistics (``JerkPlanStats`` or ``JerkRetimeStats``).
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
        self._ik: list[np.ndarray] | None = None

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
        from planner.jerk.collocation import plan_jerk
        from planner.jerk.retime import retime_jerk

        p, b, lim = self.problem, self._bounds(), self.limits
        try:
            if p.method == "retime":
                traj, stats = retime_jerk(self.robot, self.path, lim.lower, lim.upper,
                                          b["velocity"], b["acceleration"], b["effort"],
                                          b["jerk"], b["effort_rate"],
                                          gridpoints=p.retime.gridpoints)
            else:
                fixed = p.objective.kind == "minimum_torque"
                goal, tool = self._goal()
                via = self._via()
                traj, stats = plan_jerk(
                    self.robot, p.start.positions, goal, lim.lower, lim.upper,
                    b["velocity"], b["acceleration"], b["effort"], b["jerk"],
                    b["effort_rate"], intervals=p.collocation.intervals,
                    qd_start=p.start.velocities, qd_goal=getattr(p.goal, "velocities", None),
                    qdd_start=p.start.accelerations,
                    qdd_goal=getattr(p.goal, "accelerations", None), goal_tool=tool,
                    via=via,
                    duration=p.duration, fixed_duration=fixed,
                    time_weight=p.objective.time_weight,
                    torque_weight=p.objective.torque_weight)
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

    def _guesses(self) -> list[np.ndarray]:
        """Joint positions of every via point and the goal, or their guess for a tool
        target: the inverse kinematics nearest the point before, solved once."""
        if self._ik is None:
            from planner.collocation.ik import solve_ik

            out, before = [], np.asarray(self.problem.start.positions, float)
            targets = [*self.problem.via, self.problem.goal]
            names = [f"via[{i}]" for i in range(len(self.problem.via))] + ["goal"]
            for name, target in zip(names, targets, strict=True):
                if isinstance(target, ToolTarget):
                    q, err = solve_ik(self.robot, target, before, self.limits.lower,
                                      self.limits.upper)
                    if err > 1e-6:
                        raise NoSolutionError(
                            f"{name}: the tool target is out of reach within the joint "
                            f"ranges (inverse kinematics misses it by {err:.3g})")
                else:
                    q = np.asarray(target.positions, float)
                out.append(q)
                before = q
            self._ik = out
        return self._ik

    def _goal(self):
        """(joint positions of the goal or their guess, the tool target or None)."""
        goal = self.problem.goal
        if not isinstance(goal, ToolTarget):
            return goal.positions, None
        return self._guesses()[-1], (goal.position, goal.axis)

    def _via(self) -> list:
        """The via points as ``plan_jerk`` takes them: (positions or their guess, tool
        target (position, axis) or None)."""
        guesses = self._guesses()
        return [(guesses[i], (v.position, v.axis) if isinstance(v, ToolTarget) else None)
                for i, v in enumerate(self.problem.via)]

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
        p = self.problem
        scheme = "jerk_retime" if p.method == "retime" else "jerk_collocation"
        notes: list[str] = []
        if p.method == "retime":
            from planner.retime.path import build_path, position_range_failure

            waypoints = [np.ravel(np.asarray(w, float))
                         for w in (p.start.positions, *p.path, p.goal.positions)]
            self.path, notes = build_path(waypoints, self.limits, self.robot.joint_names)
            self.failure = position_range_failure(self.path, self.limits,
                                                  self.robot.joint_names)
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
            return PlanResult(success=False, status=Status.INFEASIBLE,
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
        what = ("timing of the path" if p.method == "retime" else
                f"{p.objective.kind.replace('_', '-')} motion")
        return PlanResult(success=True, status=Status.SOLVED,
                          message=(f"jerk-limited {what}: {traj.duration:.6g} s "
                                   f"({intervals} intervals)"), **common)


def check_supported(problem: Problem) -> None:
    """Raise :class:`~planner.errors.InputError` (file and key) when ``problem`` asks
    for what the jerk-limited methods do not support (see :func:`unsupported`)."""
    wrong = unsupported(problem)
    if wrong:
        raise InputError(wrong[1], file=problem.source or None, key=wrong[0])


def solve(problem: Problem, *, progress: Callable[[dict], None] | None = None) -> PlanResult:
    """Plan ``problem`` (with a jerk or effort-rate limit in force) with the jerk-limited
    method of its ``method``.

    Raises:
        InputError: the problem asks for what these methods do not support (see
            :func:`unsupported`).
    """
    check_supported(problem)
    return JerkSolve(problem, progress=progress).run()


__all__ = ["JerkSolve", "check_supported", "solve", "unsupported"]

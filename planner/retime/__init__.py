"""Retiming with TOPPRA on the planner's own dynamics.

A path through joint waypoints (:mod:`planner.retime.path`) gets its time-optimal timing
under the joint velocity, acceleration and effort limits, the efforts from the project's
Newton-Euler dynamics, friction included (:mod:`planner.retime.coefficients`). The result
is the exact trajectory ``q(t) = q(s(t))`` (:mod:`planner.retime.profile`), checked on a
dense grid and re-solved with tightened limits until it respects every limit between
gridpoints too (:mod:`planner.retime.timing`). Failures raise
:class:`~planner.errors.NoSolutionError` naming the joint and the place
(:mod:`planner.retime.diagnose`).

Entry points: :func:`retime_waypoints`, :func:`straight_line` (the baseline beside every
minimum-time plan, and the collocation's warm start) and :func:`solve` (``method:
retime`` problems).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

import planner.retime._toppra  # noqa: F401  (first: toppra without matplotlib.pyplot)
from planner.errors import InputError, NoSolutionError
from planner.limits import Limits
from planner.problem import JointTarget, Problem, RetimeOptions, ToolTarget
from planner.result import PlanResult
from planner.retime.path import JointPath, build_path
from planner.retime.timing import DENSE, time_path
from planner.robot import Robot

DEFAULT_OPTIONS = RetimeOptions()  # frozen: safe to share as a default


def _result(robot: Robot, path: JointPath, limits: Limits, sd_start: float, sd_end: float,
            options: RetimeOptions, problem: Problem, notes: list[str],
            progress: Callable[[dict], None] | None) -> PlanResult:
    timing = time_path(robot, path, limits, gridpoints=options.gridpoints, sd_start=sd_start,
                       sd_end=sd_end, progress=progress)
    traj = timing.trajectory
    intervals = len(timing.gridpoints) - 1
    return PlanResult(
        success=True, status="Ok",
        message=(f"time-optimal timing of {len(path.waypoints)} waypoints: "
                 f"{traj.duration:.6g} s ({intervals} TOPPRA intervals)"),
        problem=problem, method="retime", trajectory=traj, objective=traj.duration,
        iterations=timing.solves, build_time=timing.build_time, solve_time=timing.solve_time,
        scheme="toppra", intervals=intervals, limit_usage=timing.usage,
        verification={"dense_worst_usage": timing.usage.worst,
                      "dense_samples_per_interval": DENSE,
                      "dense_grid": "every interval's both ends and its interior",
                      "solves": timing.solves,
                      "start_speed": sd_start, "end_speed": sd_end},
        notes=notes + timing.notes)


def _speed(name: str, value: float) -> float:
    if not np.isfinite(value) or value < 0:
        raise InputError(f"must be a path speed >= 0 [1/s], got {value}", key=f"retime.{name}")
    return float(value)


def retime_waypoints(robot: Robot, waypoints, limits: Limits,
                     options: RetimeOptions = DEFAULT_OPTIONS, *, problem: Problem | None = None,
                     progress: Callable[[dict], None] | None = None) -> PlanResult:
    """Time-optimal timing of the spline through ``waypoints``.

    Args:
        robot: the arm.
        waypoints: joint positions [rad or m], shape (K, n), start and goal included.
        limits: the limits in force.
        options: gridpoints, and path speeds ``start_speed``, ``end_speed`` [1/s] (the
            path parameter runs over [0, 1]).
        problem: the problem to attach to the result (default: one built from the
            arguments).
        progress: called with {'iteration', 'objective', 'elapsed'} after each solve.

    Returns:
        A successful PlanResult: ``objective`` the duration [s], ``scheme`` 'toppra',
        ``intervals`` gridpoints - 1, ``notes`` what was done between gridpoints.

    Raises:
        InputError: malformed waypoints (shape, range, zero length) or options.
        NoSolutionError: no timing exists; the message names the joint and the place.
    """
    path, notes = build_path(waypoints, limits, robot.joint_names)
    sd_start = _speed("start_speed", options.start_speed)
    sd_end = _speed("end_speed", options.end_speed)
    if problem is None:
        wp = path.waypoints
        problem = Problem(robot, JointTarget(wp[0]), JointTarget(wp[-1]), limits=limits,
                          method="retime", path=tuple(wp[1:-1]), retime=options,
                          name="retime")
    return _result(robot, path, limits, sd_start, sd_end, options, problem, notes, progress)


def straight_line(robot: Robot, q_start, q_goal, limits: Limits,
                  options: RetimeOptions = DEFAULT_OPTIONS) -> PlanResult:
    """Time-optimal timing of the straight joint-space line from ``q_start`` to ``q_goal``
    (each shape (n,)), at rest at both ends unless ``options`` give path speeds: the
    baseline of minimum-time plans and the collocation's warm start."""
    ends = [np.ravel(np.asarray(q, float)) for q in (q_start, q_goal)]
    for name, q in zip(("start", "goal"), ends, strict=True):
        if q.shape != (robot.n,):
            raise InputError(f"must have {robot.n} positions, got {q.size}",
                             key=f"{name}.positions")
    waypoints = np.vstack(ends)
    return retime_waypoints(robot, waypoints, limits, options)


def _end_speed(path: JointPath, target: JointTarget, option: float, end: str) -> float:
    """Path speed [1/s] that gives the target's velocities along the path tangent."""
    option = _speed(f"{end}_speed", option)
    if target.velocities is None or not np.any(target.velocities):
        return option
    key = "start.velocities" if end == "start" else "goal.velocities"
    qd = np.asarray(target.velocities, float).reshape(-1)
    if qd.shape != (path.n,):
        raise InputError(f"must have {path.n} entries, got {qd.size}", key=key)
    tangent = path(0.0 if end == "start" else 1.0, 1)[0]
    speed = float(qd @ tangent / (tangent @ tangent))
    off = np.linalg.norm(qd - speed * tangent)
    unit = np.round(tangent / np.linalg.norm(tangent), 4).tolist()
    if speed <= 0 or off > 1e-6 * np.linalg.norm(qd):
        raise InputError(f"a retimed path can only move along its own tangent: the velocity "
                         f"must be a positive multiple of {unit} here", key=key)
    if option and abs(option - speed) > 1e-9 * speed:
        raise InputError(f"{end}_speed {option} disagrees with the velocity given at the "
                         f"{end} (path speed {speed:.6g})", key=f"retime.{end}_speed")
    return speed


def solve(problem: Problem, *, progress: Callable[[dict], None] | None = None) -> PlanResult:
    """Plan a ``method: retime`` problem: the time-optimal timing of the spline through
    ``[start] + path + [goal]``; start and goal velocities, when given, must lie along
    the path tangent and become the end path speeds.

    Raises:
        InputError: a tool-space goal, via points, a non-minimum-time objective, a
            velocity off the path tangent, or a malformed path.
        NoSolutionError: no timing exists, or it is longer than ``problem.duration``.
    """
    if isinstance(problem.goal, ToolTarget):
        raise InputError("method retime needs a joint-space goal (positions), not a tool "
                         "target", key="goal")
    if problem.via:
        raise InputError("method retime takes its waypoints from 'path'; 'via' is for "
                         "collocation", key="via")
    if problem.objective.kind != "minimum_time":
        raise InputError("method retime computes the time-optimal timing: the objective "
                         f"must be minimum_time, not {problem.objective.kind}", key="objective")
    waypoints = [np.ravel(np.asarray(w, float))
                 for w in (problem.start.positions, *problem.path, problem.goal.positions)]
    for k, w in enumerate(waypoints):
        if w.shape != (problem.robot.n,):
            raise InputError(f"waypoint {k} must have {problem.robot.n} positions, got "
                             f"{w.size}", key="path")
    path, notes = build_path(waypoints, problem.limits, problem.robot.joint_names)
    sd_start = _end_speed(path, problem.start, problem.retime.start_speed, "start")
    sd_end = _end_speed(path, problem.goal, problem.retime.end_speed, "end")
    result = _result(problem.robot, path, problem.limits, sd_start, sd_end, problem.retime,
                     problem, notes, progress)
    if problem.duration is not None and result.duration > problem.duration:
        result.success = False
        result.message = (f"the fastest timing of the path takes {result.duration:.6g} s, "
                          f"more than the duration bound {problem.duration:.6g} s")
        raise NoSolutionError(result.message, result)
    return result


__all__ = ["retime_waypoints", "solve", "straight_line"]

"""Retiming with TOPPRA on the planner's own dynamics.

A path through joint waypoints (:mod:`planner.retime.path`) gets its time-optimal timing
under the joint velocity, acceleration and effort limits, the efforts from the project's
Newton-Euler dynamics, friction included (:mod:`planner.retime.coefficients`). The result
is the exact trajectory ``q(s(t))`` (:mod:`planner.retime.profile`), checked between
gridpoints by :mod:`planner.check` and re-solved with tightened limits until it passes
(the method object :class:`~planner.retime.method.RetimeSolve`). When no timing exists
the result says why, naming the joint and the place (:mod:`planner.retime.diagnose`);
only malformed input raises (:class:`~planner.errors.InputError`).

Entry points: :func:`retime_waypoints`, :func:`straight_line` (the baseline beside every
minimum-time plan, and the collocation's warm start) and :func:`solve` (``method:
retime`` problems); each returns a :class:`~planner.result.PlanResult`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

import planner.retime._toppra  # noqa: F401  (first: toppra without matplotlib.pyplot)
from planner.errors import InputError
from planner.limits import Limits, ToolLimits
from planner.problem import JointTarget, Problem, RetimeOptions, ToolTarget
from planner.result import PlanResult, Status
from planner.retime.method import RetimeSolve
from planner.retime.path import JointPath, build_path
from planner.robot import Robot

DEFAULT_OPTIONS = RetimeOptions()  # frozen: safe to share as a default


def _speed(name: str, value: float) -> float:
    if not np.isfinite(value) or value < 0:
        raise InputError(f"must be a path speed >= 0 [1/s], got {value}", key=f"retime.{name}")
    return float(value)


def retime_waypoints(robot: Robot, waypoints, limits: Limits,
                     options: RetimeOptions = DEFAULT_OPTIONS, *, problem: Problem | None = None,
                     progress: Callable[[dict], None] | None = None,
                     tool_limits: ToolLimits | None = None) -> PlanResult:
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
        tool_limits: the tool's speed and tilt limits of the problem built (none by
            default).

    Returns:
        A successful PlanResult: ``objective`` the duration [s], ``scheme`` 'toppra',
        ``intervals`` gridpoints - 1, ``notes`` what was done between gridpoints.

    Raises:
        InputError: malformed waypoints (shape, range, zero length) or options.
    A path that has no timing gives a failed result (``status`` infeasible) whose
    message names the joint and the place.
    """
    path, notes = build_path(waypoints, limits, robot.joint_names)
    sd_start = _speed("start_speed", options.start_speed)
    sd_end = _speed("end_speed", options.end_speed)
    if problem is None:
        wp = path.waypoints
        problem = Problem(robot, JointTarget(wp[0]), JointTarget(wp[-1]), limits=limits,
                          method="retime", path=tuple(wp[1:-1]), retime=options,
                          name="retime", tool_limits=tool_limits or ToolLimits())
    return RetimeSolve(problem, path, sd_start=sd_start, sd_end=sd_end,
                       gridpoints=options.gridpoints, notes=notes, limits=limits,
                       progress=progress).run()


def straight_line(robot: Robot, q_start, q_goal, limits: Limits,
                  options: RetimeOptions = DEFAULT_OPTIONS, *,
                  tool_limits: ToolLimits | None = None) -> PlanResult:
    """Time-optimal timing of the straight joint-space line from ``q_start`` to ``q_goal``
    (each shape (n,)), at rest at both ends unless ``options`` give path speeds, under
    ``limits`` and ``tool_limits``: the baseline of minimum-time plans and the
    collocation's warm start."""
    ends = [np.ravel(np.asarray(q, float)) for q in (q_start, q_goal)]
    for name, q in zip(("start", "goal"), ends, strict=True):
        if q.shape != (robot.n,):
            raise InputError(f"must have {robot.n} positions, got {q.size}",
                             key=f"{name}.positions")
    waypoints = np.vstack(ends)
    return retime_waypoints(robot, waypoints, limits, options, tool_limits=tool_limits)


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

    Returns:
        The result; failed (``status`` infeasible) when no timing exists or the fastest
        is longer than ``problem.duration``.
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
    result = RetimeSolve(problem, path, sd_start=sd_start, sd_end=sd_end,
                         gridpoints=problem.retime.gridpoints, notes=notes,
                         progress=progress).run()
    if result.success and problem.duration is not None and result.duration > problem.duration:
        result.success = False
        result.status = Status.INFEASIBLE
        result.message = (f"the fastest timing of the path takes {result.duration:.6g} s, "
                          f"more than the duration bound {problem.duration:.6g} s")
    return result


__all__ = ["RetimeSolve", "retime_waypoints", "solve", "straight_line"]

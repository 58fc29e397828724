"""Solve a problem by direct collocation: guess, solve, check between points, verify.

:func:`solve` is the entry point; it returns a :class:`~planner.result.PlanResult`
whether or not a solution was found (user mistakes raise
:class:`~planner.errors.InputError`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner.collocation import ik, refine
from planner.collocation.bounds import (
    NumericNLP,
    PointFactors,
    numeric_nlp,
    objective_scale,
    uniform_fractions,
)
from planner.collocation.diagnose import failure_message
from planner.collocation.guess import Motion, default_guess, initial_point, trajectory_guess
from planner.collocation.ipopt import run, solver_for
from planner.collocation.settings import setting
from planner.collocation.solution import Solution, pack, to_trajectory, unpack
from planner.collocation.structure import structure_of
from planner.collocation.transcription import BuiltNLP, build_nlp, cached
from planner.collocation.validate import validate
from planner.collocation.verify import defects, integration_error, point_efforts
from planner.problem import Problem
from planner.result import PlanResult
from planner.trajectory import Trajectory

SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
REPORT_PER_INTERVAL = 20


@dataclass
class Attempt:
    """One IPOPT solve and what came out of it."""

    status: str
    success: bool
    iterations: int
    x: np.ndarray
    g: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    solution: Solution
    numeric: NumericNLP
    log: str
    wall: float
    objective_scale: float


def attempt(problem: Problem, built: BuiltNLP, x0: np.ndarray, factors: PointFactors,
            fractions: np.ndarray, phase_guess: np.ndarray, *, warm: Attempt | None = None,
            progress: Callable[[dict], None] | None = None) -> Attempt:
    """Solve ``built`` for ``problem`` from ``x0`` (or warm from a previous attempt, whose
    objective scale it keeps)."""
    eps = setting(problem, "regularization")
    if warm is None:
        unit = numeric_nlp(problem, built, factors=factors, fractions=fractions,
                           phase_guess=phase_guess, regularization=eps)
        scale = objective_scale(built, x0, unit.p) if setting(problem, "scale_objective") \
            else 1.0
    else:
        scale = warm.objective_scale
    num = numeric_nlp(problem, built, factors=factors, fractions=fractions,
                      phase_guess=phase_guess, regularization=eps, objective_scale=scale)
    args = {"x0": np.clip(x0, num.lbx, num.ubx), "p": num.p, "lbx": num.lbx, "ubx": num.ubx,
            "lbg": num.lbg, "ubg": num.ubg}
    if warm is not None:
        args.update(lam_x0=warm.lam_x, lam_g0=warm.lam_g)
    sol, stats, log, wall = run(built, warm is not None, args, progress, scale)
    status = str(stats.get("return_status", "unknown"))
    solution = unpack(sol["x"], built.layout, built.kernels.scales, fractions)
    return Attempt(status, status in SUCCESS, int(stats.get("iter_count", 0)), sol["x"],
                   sol["g"], sol["lam_x"], sol["lam_g"], solution, num, log, wall, scale)


def objective_value(problem: Problem, built: BuiltNLP, sol: Solution) -> float:
    """The problem's objective (without any smoothing term) at ``sol``."""
    w = problem.objective
    value = w.time_weight * sol.duration
    if w.torque_weight:
        tau, tau_mid = point_efforts(problem.robot, sol)
        load = np.sum((tau / problem.limits.effort) ** 2, axis=1)
        load_mid = np.sum((tau_mid / problem.limits.effort) ** 2, axis=1) \
            if tau_mid is not None else None
        h = np.diff(sol.t)
        scheme = built.kernels.scheme
        value += w.torque_weight * float(np.sum(scheme.quadrature(
            load[:-1], load_mid if load_mid is not None else 0.0, load[1:], h)))
    return float(value)


def solve(problem: Problem, *, guess: Trajectory | None = None,
          progress: Callable[[dict], None] | None = None) -> PlanResult:
    """Plan ``problem`` by direct collocation.

    Args:
        problem: the problem (method 'collocation').
        guess: a trajectory to start from (e.g. TOPPRA's); default: a smooth quintic
            guess with durations from the limits.
        progress: called with {'iteration', 'objective', 'inf_pr', 'inf_du', 'elapsed'}
            after each IPOPT iteration.

    Returns:
        The result; ``success`` is False (with a message saying what failed) when no
        trajectory within the limits was found.

    Raises:
        InputError: the problem is wrong as given.
    """
    validate(problem)
    t_begin = time.perf_counter()
    structure = structure_of(problem)
    fresh = not cached(structure)
    t_build = time.perf_counter()
    built = build_nlp(structure)
    if fresh:
        solver_for(built, warm=False)  # making the IPOPT solver is part of the build
    build_time = time.perf_counter() - t_build if fresh else 0.0
    notes = list(built.notes) if fresh else []
    t_solve = time.perf_counter()

    lay = built.layout
    motion: Motion = trajectory_guess(problem, guess) if guess is not None \
        else default_guess(problem)
    notes += motion.notes
    fractions = uniform_fractions(lay)
    factors = PointFactors.ones(lay)
    x0 = initial_point(lay, built.kernels.scales, motion, fractions)
    phase_guess = motion.phase_durations
    att = attempt(problem, built, x0, factors, fractions, phase_guess, progress=progress)
    attempts = [att]

    traj = None
    checked = None  # the check between points of the last trajectory
    refine_ok = True
    if att.success:
        traj = to_trajectory(problem.robot, built.kernels.scheme, att.solution)
        rounds = setting(problem, "refine_rounds")
        for r in range(rounds + 1):
            usage = checked = refine.interval_usage(traj, problem.limits, lay.midpoints)
            if usage.worst <= 1.0 + refine.TOLERANCE:
                if r:
                    notes.append(f"limits between points: met after {r} re-solve(s), worst "
                                 f"usage {usage.worst:.5f} at {refine.CHECK_PER_INTERVAL} "
                                 "samples per interval")
                break
            if r == rounds:
                refine_ok = False
                notes.append(f"limits between points: still exceeded after {rounds} "
                             f"re-solves ({refine.describe(usage, problem.robot.joint_names)})")
                break
            count = refine.tighten(factors, usage, lay.midpoints)
            notes.append(f"limits between points: round {r + 1}, worst "
                         f"{refine.describe(usage, problem.robot.joint_names)}; tightened "
                         f"{count} interval bounds and solved again")
            start = refine.slowed_start(att.solution, factors, problem.limits)
            x0 = pack(lay, built.kernels.scales, start)
            att = attempt(problem, built, x0, factors, fractions, phase_guess, warm=att,
                          progress=progress)
            attempts.append(att)
            if not att.success:
                break
            traj = to_trajectory(problem.robot, built.kernels.scheme, att.solution)
    solve_time = time.perf_counter() - t_solve
    if any(a.status == "Solved_To_Acceptable_Level" for a in attempts):
        notes.append("IPOPT stopped at its acceptable tolerance in at least one solve")
    return _result(problem, built, attempts, traj, checked, refine_ok, notes, build_time,
                   solve_time, t_begin)


def _result(problem, built, attempts, traj, checked, refine_ok, notes, build_time,
            solve_time, t_begin) -> PlanResult:
    att = attempts[-1]
    scheme = built.kernels.scheme
    iterations = sum(a.iterations for a in attempts)
    log = "\n".join([*filter(None, [ik.take_messages()]), *(a.log for a in attempts)])
    common = dict(problem=problem, method="collocation", iterations=iterations,
                  build_time=build_time, solve_time=solve_time, scheme=scheme.name,
                  intervals=built.layout.N, log=log, notes=notes)
    if not att.success:
        msg = failure_message(problem, built, att.status, att.x, att.g, att.numeric,
                              att.solution)
        last = to_trajectory(problem.robot, scheme, att.solution)
        return PlanResult(success=False, status=att.status, message=msg, trajectory=last,
                          **common)
    t0 = time.perf_counter()
    verification = verify_solution(problem, built, att.solution, checked)
    verification["time"] = time.perf_counter() - t0
    usage = traj.limit_usage(problem.limits, per_interval=REPORT_PER_INTERVAL)
    value = objective_value(problem, built, att.solution)
    if not refine_ok:
        msg = ("the limits could not be met between the collocation points: "
               + refine.describe(checked, problem.robot.joint_names) + "; try more intervals")
        return PlanResult(success=False, status="limits_between_points", message=msg,
                          trajectory=traj, objective=value, limit_usage=usage,
                          verification=verification, **common)
    msg = (f"{problem.objective.kind.replace('_', ' ')}: {traj.duration:.6g} s, objective "
           f"{value:.6g}, {iterations} IPOPT iterations")
    reached = tuple(float(traj.node_times[built.layout.target_node(i)])
                    for i in range(len(problem.via) + 1))
    return PlanResult(success=True, status=att.status, message=msg, trajectory=traj,
                      objective=value, limit_usage=usage, verification=verification,
                      target_times=reached, **common)


def verify_solution(problem: Problem, built: BuiltNLP, sol: Solution,
                    checked: refine.IntervalUsage) -> dict:
    """The checks a result carries (see :mod:`planner.collocation.verify`)."""
    scheme = built.kernels.scheme
    d = defects(scheme, sol)
    ie = integration_error(problem.robot, scheme, sol)
    return {
        "max_defect": max(d.values()),
        "max_defect_position": d["q"],
        "max_defect_velocity": d["qd"],
        "max_integration_error": ie["position"],
        "max_integration_error_velocity": ie["velocity"],
        "integration_error_relative": ie["relative"],
        "worst_limit_usage": checked.worst,
        "limit_check_per_interval": refine.CHECK_PER_INTERVAL,
        "regularization": setting(problem, "regularization") if built.structure.regularized
        else 0.0,
    }

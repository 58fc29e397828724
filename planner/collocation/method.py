"""The collocation method object: one solve of one problem, and everything it owns.

:class:`CollocationSolve` holds the problem, the built NLP, the guess, the fractions of
the limits enforced at each collocation point (:class:`~planner.collocation.bounds.PointFactors`)
and every IPOPT attempt. Its surface:

- :meth:`~CollocationSolve.build`: the NLP of the problem's structure (from the cache
  when this process built it before) and its IPOPT solver;
- :meth:`~CollocationSolve.attempt`: one IPOPT solve under the current bounds (the
  first from the guess, later ones warm from the previous attempt);
- :meth:`~CollocationSolve.tighten`, :meth:`~CollocationSolve.resolve`: what the check
  between points (:func:`planner.check.check_and_resolve`) calls on a method;
- :meth:`~CollocationSolve.verify`: the verification record of the final solution;
- :meth:`~CollocationSolve.explain_failure`: why the last attempt failed, in words;
- :meth:`~CollocationSolve.run`: all of the above, returning a
  :class:`~planner.result.PlanResult` whether or not a solution was found.

:func:`solve` is ``CollocationSolve(problem, ...).run()``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from planner.check import MARGIN, Check, check_and_resolve
from planner.collocation.bounds import (
    NumericNLP,
    PointFactors,
    numeric_nlp,
    objective_scale,
    uniform_fractions,
)
from planner.collocation.diagnose import failure_message
from planner.collocation.guess import Motion, default_guess, initial_point, trajectory_guess
from planner.collocation.ipopt import SUCCESS, run, solver_for, status_of
from planner.collocation.nlp import BuiltNLP, build_nlp, is_built, structure_of
from planner.collocation.nlp.clearance import tighten_clearance
from planner.collocation.settings import setting
from planner.collocation.solution import Solution, pack, to_trajectory, unpack
from planner.collocation.validate import validate
from planner.collocation.verify import defects, integration_error, point_efforts
from planner.limits import Limits
from planner.problem import Problem
from planner.result import PlanResult, Status, verification_record
from planner.trajectory import Trajectory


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


class CollocationSolve:
    """One collocation solve of ``problem`` (method 'collocation').

    Args:
        problem: the problem; checked at once (:class:`~planner.errors.InputError`).
        guess: a trajectory to start from (e.g. TOPPRA's); default: a smooth quintic
            guess with durations from the limits.
        progress: called with {'iteration', 'objective', 'inf_pr', 'inf_du', 'elapsed'}
            after each IPOPT iteration.

    Attributes:
        problem, limits: the problem and its effective limits.
        built: the built NLP (after :meth:`build`).
        factors: the fractions of the limits enforced at each collocation point.
        attempts: every IPOPT solve, in order.
        notes: what was done, for the result.
        build_time: the wall time of the build [s] (0 when the NLP was cached).
    """

    def __init__(self, problem: Problem, *, guess: Trajectory | None = None,
                 progress: Callable[[dict], None] | None = None,
                 motion: Motion | None = None) -> None:
        validate(problem)
        self.problem = problem
        self.limits: Limits = problem.limits
        self.guess = guess
        self.motion = motion  # a ready guessed motion (the avoidance guess), else None
        self.progress = progress
        self.built: BuiltNLP | None = None
        self.factors: PointFactors | None = None
        self.attempts: list[Attempt] = []
        self.notes: list[str] = []
        self.build_time = 0.0
        self._fractions: np.ndarray | None = None
        self._phase_guess: np.ndarray | None = None
        self._trajectory: Trajectory | None = None

    # -- the steps ------------------------------------------------------------------
    def build(self) -> BuiltNLP:
        """The NLP of the problem's structure (built once per process and structure),
        with its cold-start IPOPT solver; the limits enforced in full at every point."""
        structure = structure_of(self.problem)
        fresh = not is_built(structure)
        t0 = time.perf_counter()
        self.built = build_nlp(structure)
        if fresh:
            solver_for(self.built, warm=False)  # making the IPOPT solver is part of the build
            self.build_time = time.perf_counter() - t0
            self.notes += self.built.notes
        self.factors = PointFactors.ones(self.built.layout)
        self._fractions = uniform_fractions(self.built.layout)
        return self.built

    def attempt(self) -> Attempt:
        """One IPOPT solve under the current bounds: the first from the guess; later ones
        warm from the previous attempt, slowed down into the tightened bounds."""
        built, lay = self.built, self.built.layout
        scales = built.kernels.scales
        previous = self.attempts[-1] if self.attempts else None
        if previous is None:
            if self.motion is not None:
                motion = self.motion
            elif self.guess is not None:
                motion = trajectory_guess(self.problem, self.guess)
            else:
                motion = default_guess(self.problem)
            self.notes += motion.notes
            self._phase_guess = motion.phase_durations
            x0 = initial_point(lay, scales, motion, self._fractions)
        else:
            x0 = pack(lay, scales, slowed_start(previous.solution, self.factors, self.limits))
        att = self._solve(x0, previous)
        self.attempts.append(att)
        self._trajectory = to_trajectory(self.problem.robot, built.kernels.scheme,
                                         att.solution) if att.success else None
        return att

    def _solve(self, x0: np.ndarray, warm: Attempt | None) -> Attempt:
        problem, built = self.problem, self.built
        eps = setting(problem, "regularization")

        def numbers(scale: float) -> NumericNLP:
            return numeric_nlp(problem, built, factors=self.factors, fractions=self._fractions,
                               phase_guess=self._phase_guess, regularization=eps,
                               objective_scale=scale)

        if warm is not None:
            scale = warm.objective_scale
        elif setting(problem, "scale_objective"):
            scale = objective_scale(built, x0, numbers(1.0).p)
        else:
            scale = 1.0
        num = numbers(scale)
        args = {"x0": np.clip(x0, num.lbx, num.ubx), "p": num.p, "lbx": num.lbx,
                "ubx": num.ubx, "lbg": num.lbg, "ubg": num.ubg}
        if warm is not None:
            args.update(lam_x0=warm.lam_x, lam_g0=warm.lam_g)
        sol, stats, log, wall = run(built, warm is not None, args, self.progress, scale)
        status = str(stats.get("return_status", "unknown"))
        solution = unpack(sol["x"], built.layout, built.kernels.scales, self._fractions)
        return Attempt(status, status in SUCCESS, int(stats.get("iter_count", 0)), sol["x"],
                       sol["g"], sol["lam_x"], sol["lam_g"], solution, num, log, wall, scale)

    # -- what the check between points calls ----------------------------------------
    @property
    def trajectory(self) -> Trajectory | None:
        """The trajectory of the last successful attempt (None after a failure)."""
        return self._trajectory

    def tighten(self, check: Check) -> str:
        """Lower the bounds at the collocation points of every interval where ``check``
        found an excess (see :meth:`PointFactors.tighten`)."""
        count = self.factors.tighten(check, self.built.layout.midpoints, MARGIN)
        raised = tighten_clearance(self.factors.clearance, check, self.problem.clearance)
        words = [f"{count} interval bounds"] if count else []
        words += [f"the clearance margin on {raised} intervals"] if raised else []
        return ", ".join(words)

    def resolve(self) -> bool:
        """Solve again (warm) under the tightened bounds; whether that solve succeeded."""
        return self.attempt().success

    # -- the outcome ----------------------------------------------------------------
    def objective_value(self, sol: Solution) -> float:
        """The problem's objective (without any smoothing term) at ``sol``."""
        problem = self.problem
        w = problem.objective
        value = w.time_weight * sol.duration
        if w.torque_weight:
            tau, tau_mid = point_efforts(problem.robot, sol)
            load = np.sum((tau / self.limits.effort) ** 2, axis=1)
            load_mid = np.sum((tau_mid / self.limits.effort) ** 2, axis=1) \
                if tau_mid is not None else 0.0
            scheme = self.built.kernels.scheme
            value += w.torque_weight * float(np.sum(scheme.quadrature(
                load[:-1], load_mid, load[1:], np.diff(sol.t))))
        return float(value)

    def verify(self, check: Check, resolves: int) -> dict:
        """The verification record of the last attempt's solution, whose check between
        points is ``check`` (see :func:`planner.result.verification_record`)."""
        t0 = time.perf_counter()
        scheme = self.built.kernels.scheme
        sol = self.attempts[-1].solution
        d = defects(scheme, sol)
        ie = integration_error(self.problem.robot, scheme, sol)
        weight = setting(self.problem, "regularization") \
            if self.built.structure.regularized else 0.0
        measured = dict(max_defect=max(d.values()), max_defect_position=d["q"],
                        max_defect_velocity=d["qd"], max_integration_error=ie["position"],
                        max_integration_error_velocity=ie["velocity"],
                        integration_error_relative=ie["relative"], regularization=weight)
        return verification_record(check, resolves, time=time.perf_counter() - t0, **measured)

    def explain_failure(self) -> str:
        """Why the last attempt failed, in words (see :mod:`planner.collocation.diagnose`)."""
        return failure_message(self.problem, self.built, self.attempts[-1])

    def run(self) -> PlanResult:
        """Build, solve, check between points (tighten and re-solve while it fails),
        verify: the result, solved or not."""
        self.build()
        t_solve = time.perf_counter()
        self.attempt()
        refinement = None
        if self.attempts[-1].success:
            refinement = check_and_resolve(self, setting(self.problem, "refine_rounds"))
            self.notes += refinement.notes
        solve_time = time.perf_counter() - t_solve
        if any(a.status == "Solved_To_Acceptable_Level" for a in self.attempts):
            self.notes.append("IPOPT stopped at its acceptable tolerance in at least one solve")
        return self._result(refinement, solve_time)

    def _result(self, refinement, solve_time: float) -> PlanResult:
        problem, att = self.problem, self.attempts[-1]
        scheme = self.built.kernels.scheme
        iterations = sum(a.iterations for a in self.attempts)
        common = dict(problem=problem, method="collocation", iterations=iterations,
                      build_time=self.build_time, solve_time=solve_time, scheme=scheme.name,
                      intervals=self.built.layout.N, log="\n".join(a.log for a in self.attempts),
                      notes=self.notes, solver_status=att.status)
        if not att.success:
            last = to_trajectory(problem.robot, scheme, att.solution)
            return PlanResult(success=False, status=status_of(att.status),
                              message=self.explain_failure(), trajectory=last, **common)
        check = refinement.check
        traj = self.trajectory
        common.update(trajectory=traj, objective=self.objective_value(att.solution),
                      limit_usage=check.limit_usage(),
                      verification=self.verify(check, refinement.resolves))
        if not refinement.passed:
            msg = ("the limits could not be met between the collocation points: "
                   + check.describe() + "; try more intervals")
            return PlanResult(success=False, status=Status.LIMITS_BETWEEN_POINTS, message=msg,
                              **common)
        msg = (f"{problem.objective.kind.replace('_', ' ')}: {traj.duration:.6g} s, objective "
               f"{common['objective']:.6g}, {iterations} IPOPT iterations")
        reached = tuple(float(traj.node_times[self.built.layout.target_node(i)])
                        for i in range(len(problem.via) + 1))
        return PlanResult(success=True, status=Status.SOLVED, message=msg,
                          target_times=reached, **common)


def slowed_start(sol: Solution, factors: PointFactors, limits: Limits,
                 margin: float = MARGIN) -> Solution:
    """``sol`` slowed down uniformly in time so that its velocities and accelerations
    keep the tightened bounds at every point, with a small margin.

    Slowing by a factor ``lam`` (durations times ``lam``, velocities over ``lam``,
    accelerations over ``lam^2``) keeps every collocation equation satisfied, so the
    re-solve starts from a point that satisfies the equations and lies inside the
    tightened velocity and acceleration bounds (efforts, whose gravity part does not
    scale, nearly so) instead of one pushed onto those bounds.
    """
    lam = 1.0
    for pts_v, pts_a, f in ((sol.qd, sol.qdd, factors.node), (sol.qd_mid, sol.qdd_mid,
                                                                factors.mid)):
        if not len(pts_v):
            continue
        lam = max(lam, float(np.max(np.abs(pts_v) / (limits.velocity * f["velocity"]))))
        acc = np.where(np.isfinite(limits.acceleration), limits.acceleration, np.inf)
        lam = max(lam, float(np.sqrt(np.max(np.abs(pts_a) / (acc * f["acceleration"])))))
    lam *= 1.0 + margin
    return Solution(sol.durations * lam, sol.t * lam, sol.t_mid * lam, sol.q, sol.qd / lam,
                    sol.qdd / lam**2, sol.q_mid, sol.qd_mid / lam, sol.qdd_mid / lam**2)


def solve(problem: Problem, *, guess: Trajectory | None = None,
          progress: Callable[[dict], None] | None = None) -> PlanResult:
    """Plan ``problem`` by direct collocation: ``CollocationSolve(...).run()``.

    Returns:
        The result; ``success`` is False (with a status and a message saying what failed)
        when no trajectory within the limits was found.

    Raises:
        InputError: the problem is wrong as given.
    """
    if problem.obstacles and guess is None:
        from planner.collocation.avoidance import solve_avoiding

        return solve_avoiding(problem, progress=progress)
    return CollocationSolve(problem, guess=guess, progress=progress).run()

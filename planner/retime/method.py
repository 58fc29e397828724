"""The retiming method object: one time-optimal timing of one path, and what it owns.

TOPPRA enforces the limits at its gridpoints only. :class:`RetimeSolve` holds the path,
its gridpoints and effort coefficients, the limits it currently hands TOPPRA (the true
ones, tightened where the check between points found an excess) and the TOPPRA solves.
Its surface:

- :meth:`~RetimeSolve.build`: gridpoints and coefficients along the path, and the
  checks that need no solve (the end speeds within the velocity limits, the spline
  within the joint ranges);
- :meth:`~RetimeSolve.attempt`: TOPPRA under the current limits (re-linearised
  :data:`LIN_PASSES` times with viscous friction), composed into the exact trajectory
  ``q(s(t))``;
- :meth:`~RetimeSolve.tighten`, :meth:`~RetimeSolve.resolve`: what the check between
  points (:func:`planner.check.check_and_resolve`) calls: each velocity, acceleration or
  effort limit exceeded on the dense grid is lowered by the kind's rule;
- :meth:`~RetimeSolve.verify`, :meth:`~RetimeSolve.explain_failure`;
- :meth:`~RetimeSolve.run` (:class:`~planner.solve.MethodSolve`'s): all of the above, returning a
  :class:`~planner.result.PlanResult`, solved or not (never raising for a problem that
  has no timing).

Every solve keeps its limits :data:`ROUND_OFF` inside the true ones, so that TOPPRA's
saturated gridpoints do not exceed them by round-off.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np

from planner.check import MARGIN, PER_INTERVAL, Check, kind
from planner.constraints import active, joint_limit_constraints
from planner.limits import Limits
from planner.problem import Problem
from planner.result import PlanResult, Status, exported_position_usage, verification_record
from planner.retime.coefficients import PathCoefficients, build_rows, compute_coefficients
from planner.retime.diagnose import end_speed_failure, explain
from planner.retime.path import JointPath, make_gridpoints
from planner.retime.profile import Profile, compose_trajectory, run_toppra
from planner.solve import MethodSolve
from planner.trajectory import Trajectory

MAX_SOLVES = 8  # rounds of TOPPRA solves: the first and up to 7 with tightened limits
LIN_PASSES = 3  # solves per round with viscous friction: re-linearised at the last one
ROUND_OFF = 1e-9  # every solve's limits are this much inside, for TOPPRA's round-off
TIMED = tuple(c for c in joint_limit_constraints() if c.timed)  # the joint limits TOPPRA is given
TIMED_KINDS = tuple(c.name for c in TIMED)  # their names


class RetimeSolve(MethodSolve):
    """The time-optimal timing of ``path`` for ``problem``.

    Args:
        problem: the problem (its robot, effective limits and name are used).
        path: the geometric path.
        sd_start, sd_end: path speed at the ends [1/s] (s runs over [0, 1]).
        gridpoints: number of TOPPRA gridpoints (None: see :func:`make_gridpoints`).
        notes: what was done to the input before (dropped waypoints).
        limits: the limits to respect (default: the problem's).
        progress: called with {'iteration', 'objective', 'elapsed'} after each solve.

    Attributes:
        limits: the true (effective) limits; ``factors``: kind -> (n,) fractions of
            them handed to TOPPRA.
        gridpoints, coefficients: s at the gridpoints, and the effort coefficients there.
        solves: TOPPRA solves run; ``profile``: the last one's outcome.
        failure: why the last step failed, '' while none did (a failed result's status is
            infeasible; ``solver_status`` keeps TOPPRA's return code).
    """

    def __init__(self, problem: Problem, path: JointPath, *, sd_start: float = 0.0,
                 sd_end: float = 0.0, gridpoints: int | None = None,
                 notes: list[str] | None = None, limits: Limits | None = None,
                 progress: Callable[[dict], None] | None = None) -> None:
        super().__init__(problem, progress)
        self.robot = problem.robot
        self.limits: Limits = problem.limits if limits is None else limits
        self.path = path
        self.sd_start, self.sd_end = sd_start, sd_end
        self.requested_gridpoints = gridpoints
        self.notes = list(notes or [])
        self.factors = {k: np.full(self.limits.n, 1.0 - ROUND_OFF) for k in TIMED_KINDS}
        # the constraints of planner.constraints the problem sets: the joint limits (the
        # position range a property of the path, the others TOPPRA's joint rows) and the
        # rest (TOPPRA takes those that bound sd^2 along the path, with a fraction of
        # their limit each; the others are properties of the path)
        if limits is not None and limits is not problem.limits:
            problem = dataclasses.replace(problem, limits=limits)
            self.problem = problem
        self.constraints = active(problem, joints=True, every=True)
        self.factors.update({c.name: np.array([1.0 - ROUND_OFF]) for c in self.constraints
                             if c.bounds_path_speed})
        self.gridpoints: np.ndarray | None = None
        self.coefficients: PathCoefficients | None = None
        self.solves = 0
        self.rounds = 0
        self.profile: Profile | None = None
        self.failure = ""
        self.build_time = 0.0
        self._trajectory: Trajectory | None = None
        self._started = 0.0

    # -- the steps ------------------------------------------------------------------
    def build(self) -> bool:
        """Gridpoints and coefficients; False (with :attr:`failure`) when the path
        cannot be timed whatever TOPPRA does."""
        self._started = time.perf_counter()
        for c in self.constraints:  # what the path's geometry alone breaks (the range,
            # the tilt, the clearance: planner.retime.clearance)
            self.failure = self.failure or c.path_failure(self.problem, self.path)
        if not self.failure:
            self.gridpoints = make_gridpoints(self.path, self.requested_gridpoints)
            self.coefficients = compute_coefficients(self.robot, self.path, self.gridpoints)
            self.failure = end_speed_failure(self.robot, self.path, self.coefficients,
                                             self.limits, self.sd_start, self.sd_end)
        self.build_time = time.perf_counter() - self._started
        return not self.failure

    def solve_limits(self) -> Limits:
        """The limits handed to TOPPRA: the true ones times :attr:`factors`."""
        return dataclasses.replace(self.limits, **{c.name: c.bound(self.limits)
                                                   * self.factors[c.name] for c in TIMED})

    def attempt(self) -> bool:
        """TOPPRA under the current limits, composed into :attr:`trajectory`; False
        (with :attr:`failure`) when no timing was found."""
        coef, limits = self.coefficients, self.solve_limits()
        self.rounds += 1
        x_lin = None
        passes = LIN_PASSES if np.any(coef.viscous != 0) else 1
        for _ in range(passes):
            rows = self._with_constraints(build_rows(coef, limits, x_lin))
            profile = self.profile = run_toppra(self.path, self.gridpoints, rows,
                                                self.sd_start, self.sd_end)
            self.solves += 1
            if not profile.ok:
                self._trajectory = None
                self.failure = explain(self, rows, margins=self.rounds > 1)
                return False
            x_lin = profile.x
        traj = compose_trajectory(self.robot, self.path, self.gridpoints, profile.x)
        if not np.isfinite(traj.duration):
            self._trajectory = None
            self.failure = self._stalled(profile.x, limits)
            return False
        self._trajectory = traj
        if self.progress is not None:
            self.progress({"iteration": self.solves, "objective": traj.duration,
                           "elapsed": time.perf_counter() - self._started})
        return True

    def _with_constraints(self, rows):
        """``rows`` with the bounds of ``sd^2`` of the problem's constraints added."""
        x_max = rows.x_max
        for c in (c for c in self.constraints if c.bounds_path_speed):
            bound = c.path_speed_bound(self.problem, self.coefficients.q,
                                       self.coefficients.qs, float(self.factors[c.name][0]))
            if bound is not None:
                x_max = np.minimum(x_max, bound)
        return dataclasses.replace(rows, x_max=x_max)

    def _stalled(self, x: np.ndarray, limits: Limits) -> str:
        """Why a profile stops on a whole interval (infinite duration)."""
        coef = self.coefficients
        i = int(np.flatnonzero((x[:-1] <= 0) & (x[1:] <= 0))[0])
        ratio = np.abs(coef.c[i]) / limits.effort
        j = int(np.argmax(ratio))
        return (f"no timing of the path respects the limits: the path speed must be zero "
                f"from s = {coef.s[i]:.4f} to {coef.s[i + 1]:.4f} (segment "
                f"{self.path.segment_of(coef.s[i])}); holding the arm there takes "
                f"{100 * ratio[j]:.2f} % of the effort limit of joint "
                f"{self.robot.joint_names[j]}")

    # -- what the check between points calls ----------------------------------------
    @property
    def trajectory(self) -> Trajectory | None:
        return self._trajectory

    def tighten(self, check: Check) -> str:
        """Lower each velocity, acceleration or effort limit that ``check`` found
        exceeded (per joint, by the kind's rule with the fraction handed to TOPPRA as
        the reference: TOPPRA saturates it at the gridpoints)."""
        what = []
        for name in (*TIMED_KINDS, *(c.name for c in self.constraints if c.bounds_path_speed)):
            if name not in check.window:
                continue
            over = check.over(name).any(axis=0)
            if not np.any(over):
                continue
            usage = check.per_item(name)
            f = self.factors[name]
            f[over] = kind(name).tightened(f[over], usage[over], MARGIN)
            items = check.items[name]
            what += [f"the {name} limit of {items[j]}" for j in np.flatnonzero(over)]
        return ", ".join(what)

    def resolve(self) -> bool:
        return self.attempt()

    # -- the outcome ----------------------------------------------------------------
    def verify(self, check: Check, resolves: int) -> dict:
        """The verification record: the check between points; defects, integration
        error and regularization are None (the trajectory is the exact composition of
        the path with the timing); the position range is checked on the exported rows
        too."""
        lim = self.limits
        exported = exported_position_usage(self.trajectory, lim.lower, lim.upper,
                                           self.problem.output_rate)
        return verification_record(check, resolves, exported_position_usage=exported)

    def explain_failure(self) -> str:
        return self.failure

    # -- the steps of MethodSolve.run ------------------------------------------------
    max_resolves = MAX_SOLVES - 1

    def prepare(self) -> bool:
        return self.build()

    def first_solve(self) -> bool:
        return self.attempt()

    def outcome(self, refinement, solve_time: float) -> PlanResult:
        """The result of the timing, solved or not."""
        intervals = None if self.gridpoints is None else len(self.gridpoints) - 1
        common = dict(problem=self.problem, method="retime", iterations=self.solves,
                      build_time=self.build_time, solve_time=solve_time, scheme="toppra",
                      intervals=intervals,
                      solver_status="" if self.profile is None else str(self.profile.code))
        if refinement is None or refinement.solve_failed:
            return PlanResult(success=False, status=Status.INFEASIBLE,
                              message=self.explain_failure(), notes=self.notes, **common)
        check, traj = refinement.check, self.trajectory
        common.update(trajectory=traj, objective=traj.duration,
                      limit_usage=check.limit_usage(),
                      verification=self.verify(check, refinement.resolves),
                      notes=self.notes + [self._summary()] + refinement.notes)
        if not refinement.passed or not common["verification"]["passed"]:
            return PlanResult(
                success=False, status=Status.LIMITS_BETWEEN_POINTS,
                message=(f"the retimed path still exceeds a limit between gridpoints after "
                         f"{self.solves} solves with tightened limits ({check.describe()}); "
                         "more gridpoints may help"), **common)
        return PlanResult(
            success=True, status=Status.SOLVED,
            message=(f"time-optimal timing of {len(self.path.waypoints)} waypoints: "
                     f"{traj.duration:.6g} s ({intervals} TOPPRA intervals)"), **common)

    def _summary(self) -> str:
        tight = [f"{k} of {self.robot.joint_names[j]} by {100 * (1 - self.factors[k][j]):.2g} %"
                 for k in TIMED_KINDS
                 for j in np.flatnonzero(self.factors[k] < 1.0 - ROUND_OFF)]
        text = (f"TOPPRA on {len(self.gridpoints)} gridpoints; limits checked on "
                f"{PER_INTERVAL + 1} samples per interval, both ends included; ")
        return text + ("no limit was exceeded between gridpoints" if not tight else
                       "limits tightened to pass that check: " + ", ".join(tight)
                       + f" ({self.solves} solves)")

"""The outcome of planning: one result type for every method, with a closed set of
statuses and one verification record.

- :class:`Status`: what happened, one of a closed set (a ``str`` enum, so it prints and
  serialises as its value: ``'solved'``, ``'infeasible'``, ...). The solver's own word
  (IPOPT's return status, TOPPRA's return code) is kept apart in
  :attr:`PlanResult.solver_status`.
- :class:`PlanResult`: what :func:`planner.plan` returns for every well-formed problem,
  solved or not.
- :func:`verification_record`: the ``verification`` dict, with the same keys for every
  method (:data:`VERIFICATION_KEYS`).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from planner.problem import Problem
from planner.trajectory import LimitUsage, Trajectory

if TYPE_CHECKING:
    from planner.check import Check


class Status(enum.StrEnum):
    """What came of a plan.

    - ``SOLVED``: a solution that keeps every limit (on the check's dense grid).
    - ``INFEASIBLE``: no solution exists (the solver proved the constraints
      infeasible, no timing of the path respects the limits, or the fastest motion is
      longer than the duration bound).
    - ``LIMITS_BETWEEN_POINTS``: solutions were found, but the check between points
      still failed after the method's re-solves with tightened bounds.
    - ``UNREACHABLE``: a tool target lies beyond the arm's reach.
    - ``ITERATION_LIMIT``: the solver stopped at its iteration (or time) limit.
    - ``SOLVER_FAILED``: the solver failed for another reason (restoration failed,
      steps too small, a NaN in a function); ``solver_status`` says which.
    """

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    LIMITS_BETWEEN_POINTS = "limits_between_points"
    UNREACHABLE = "unreachable"
    ITERATION_LIMIT = "iteration_limit"
    SOLVER_FAILED = "solver_failed"


@dataclass(eq=False)
class PlanResult:
    """What a planning method returns.

    Attributes:
        success: True when the trajectory is a solution that respects every limit
            (``status`` is ``Status.SOLVED``).
        status: a :class:`Status` (a plain string of the set is converted).
        message: one sentence for a user: what was done or what failed and why.
        problem: the problem solved.
        method: 'collocation' or 'retime'.
        trajectory: the trajectory (None when no trajectory could be made; a failed
            solve may keep its last iterate here for debugging).
        objective: the objective value, or None.
        iterations: solver iterations (summed over re-solves; TOPPRA solves for the
            retiming).
        build_time, solve_time: wall time [s] spent building and solving.
        scheme: the interpolant ('hermite_simpson', 'trapezoidal', 'toppra', ...).
        intervals: number of mesh intervals of the final solve.
        limit_usage: worst usage of each joint limit per joint, on the check's grid.
        verification: see :func:`verification_record` (empty when no trajectory was
            checked).
        baseline: for minimum-time plans, the TOPPRA retiming of the straight joint line:
            {'duration': s, 'ratio': planned / baseline, ...}; None otherwise.
        log: the solver's full log text.
        notes: what was done to make the result sound (refinements, margins).
        target_times: when each via point, then the goal, is reached [s] (collocation;
            empty when not known).
        solver_status: the solver's own status word ('Solve_Succeeded',
            'Infeasible_Problem_Detected', TOPPRA's return code, ...), '' when no solver
            ran.
    """

    success: bool
    status: Status
    message: str
    problem: Problem
    method: str
    trajectory: Trajectory | None = None
    objective: float | None = None
    iterations: int = 0
    build_time: float = 0.0
    solve_time: float = 0.0
    scheme: str | None = None
    intervals: int | None = None
    limit_usage: LimitUsage | None = None
    verification: dict[str, Any] = field(default_factory=dict)
    baseline: dict[str, Any] | None = None
    log: str = ""
    notes: list[str] = field(default_factory=list)
    target_times: tuple[float, ...] = ()
    solver_status: str = ""

    def __post_init__(self) -> None:
        self.status = Status(self.status)  # a ValueError outside the closed set

    @property
    def duration(self) -> float | None:
        return None if self.trajectory is None else self.trajectory.duration


# The verification record: the same keys for every method. Values a method does not
# have are None by design (the retiming composes the exact trajectory q(s(t)) of its
# path: it has no collocation equations to leave defects in and no integration error).
VERIFICATION_KEYS = (
    "passed",  # bool: the check between points passed (usage <= 1 + tolerance)
    "worst_limit_usage",  # float: the worst usage over every kind and item
    "worst_usage",  # {kind: float}: the worst usage per kind of the check
    "per_interval",  # int: the check's grid, per_interval + 1 samples per interval
    "tolerance",  # float: the accepted usage above 1
    "resolves",  # int: re-solves with tightened bounds
    "max_defect",  # float | None: the largest residual of the scheme's equations
    "max_defect_position",  # float | None [rad or m]
    "max_defect_velocity",  # float | None [rad/s or m/s]
    "max_integration_error",  # float | None: local integration error, position [rad or m]
    "max_integration_error_velocity",  # float | None [rad/s or m/s]
    "integration_error_relative",  # float | None
    "regularization",  # float | None: weight of the collocation's smoothing term
    "time",  # float: wall time of the verification [s]
)


def verification_record(check: Check, resolves: int, *, time: float = 0.0,
                        **measured: float | None) -> dict[str, Any]:
    """The ``verification`` dict of a result whose trajectory ``check`` checked.

    Args:
        check: the check between points of the final trajectory.
        resolves: the re-solves run with tightened bounds.
        time: the verification's wall time [s].
        measured: the method's further measures, by their keys in
            :data:`VERIFICATION_KEYS` (defects, integration error, regularization); the
            ones not given are None.
    """
    unknown = set(measured) - set(VERIFICATION_KEYS)
    if unknown:
        raise KeyError(f"not verification keys: {sorted(unknown)}")
    record = dict.fromkeys(VERIFICATION_KEYS)
    record.update(passed=check.passed, worst_limit_usage=check.worst,
                  worst_usage=check.worst_usage, per_interval=check.per_interval,
                  tolerance=check.tolerance, resolves=resolves, time=time, **measured)
    return record


__all__ = ["VERIFICATION_KEYS", "PlanResult", "Status", "verification_record"]

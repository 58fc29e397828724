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

from planner.model import range_middle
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
    - ``INACCURATE``: solutions were found, but their planned efforts did not reproduce
      the motion within the accuracy asked for (local integration error), even after
      refining the mesh as far as allowed; or their defects stayed above tolerance.
    - ``UNREACHABLE``: a tool target lies beyond the arm's reach.
    - ``ITERATION_LIMIT``: the solver stopped at its iteration (or time) limit.
    - ``SOLVER_FAILED``: the solver failed for another reason (restoration failed,
      steps too small, a NaN in a function); ``solver_status`` says which.
    """

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    LIMITS_BETWEEN_POINTS = "limits_between_points"
    INACCURATE = "inaccurate"
    UNREACHABLE = "unreachable"
    ITERATION_LIMIT = "iteration_limit"
    SOLVER_FAILED = "solver_failed"


@dataclass(eq=False)
class PlanResult:
    """What a planning method returns.

    Attributes:
        success: True when the trajectory is a solution whose every check of the
            verification passes (``status`` is ``Status.SOLVED``; see
            ``verification['checks']``).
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
        solver_end: a successful IPOPT collocation plan's end (its final point and
            multipliers on its final mesh), which ``planner.plan(..., warm_from=result)``
            starts a nearby problem's solve from; None for the other methods and for
            failures. Not written to any file.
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
    solver_end: Any = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.status = Status(self.status)  # a ValueError outside the closed set

    @property
    def duration(self) -> float | None:
        return None if self.trajectory is None else self.trajectory.duration


# The verification record: the same keys for every method. Values a method does not
# have are None by design (the retiming composes the exact trajectory q(s(t)) of its
# path: it has no collocation equations to leave defects in and no integration error).
VERIFICATION_KEYS = (
    "passed",  # bool: every check of 'checks' passes (none 'fail')
    "checks",  # {positions, limits, defects, accuracy: 'pass' | 'fail' | 'not applicable'}
    "worst_limit_usage",  # float: the worst usage over every kind and item
    "worst_usage",  # {kind: float}: the worst usage per kind of the check
    "per_interval",  # int: the check's grid, per_interval + 1 samples per interval
    "tolerance",  # float: the accepted usage above 1 (every kind but the position range)
    "position_tolerance",  # float: the accepted position usage above 1 (0: a hard stop)
    "exported_position_usage",  # float | None: worst position usage on the exported rows
    "resolves",  # int: re-solves with tightened bounds
    "max_defect",  # float | None: the largest residual of the scheme's equations
    "max_defect_position",  # float | None [rad or m]
    "max_defect_velocity",  # float | None [rad/s or m/s]
    "defect_tolerance",  # float | None: the largest accepted defect [rad, m, rad/s, m/s]
    "max_integration_error",  # float | None: local integration error, position [rad or m]
    "max_integration_error_velocity",  # float | None [rad/s or m/s]
    "integration_error_relative",  # float | None
    "accuracy_tolerance",  # float | None: the largest accepted integration_error_relative
    "integration_note",  # str | None: why the integration check stopped, '' when it ran
    "mesh",  # {intervals, min_interval, max_interval [s], refinements} | None
    "regularization",  # float | None: weight of the collocation's smoothing term
    "time",  # float: wall time of the verification [s]
)

PASS, FAIL, NOT_APPLICABLE = "pass", "fail", "not applicable"
POSITION_TOLERANCE = 0.0  # a position range is a hard stop


def exported_position_usage(trajectory: Trajectory, lower, upper, rate: float) -> float:
    """The worst position usage over the rows a plan exports at ``rate`` [1/s]: 1 at a
    bound of ``[lower, upper]`` (each shape (n,)), above 1 outside the range."""
    import numpy as np

    q = trajectory.sample_uniform(rate).q
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    mid, half = range_middle(lower, upper)  # a continuous joint: usage 0
    usage = float(np.max(np.abs(q - mid) / half))
    outside = bool(np.any((q < lower) | (q > upper)))  # exact, whatever the rounding above
    return max(usage, float(np.nextafter(1.0, 2.0))) if outside else min(usage, 1.0)


def exported_position_excess(trajectory: Trajectory, lower, upper, rate: float) -> str:
    """Where the rows a plan exports at ``rate`` [1/s] leave a position range the most,
    in words: the joint, the row's time and the value in full (the value and the limit
    can differ only in the last digits), or '' when no row leaves its range."""
    import numpy as np

    s = trajectory.sample_uniform(rate)
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    excess = np.maximum(s.q - upper, lower - s.q)  # (N, n), > 0 outside
    if not np.any(excess > 0):
        return ""
    row, j = np.unravel_index(int(np.argmax(excess)), excess.shape)
    value = float(s.q[row, j])
    side, bound = ("above its upper", upper[j]) if value > upper[j] else ("below its lower",
                                                                         lower[j])
    return (f"{trajectory.joint_names[j]} = {value!r} at t = {float(s.t[row])!r} s, "
            f"{side} limit {float(bound)!r}")


def verification_record(check: Check, resolves: int, *, time: float = 0.0,
                        **measured: Any) -> dict[str, Any]:
    """The ``verification`` dict of a result whose trajectory ``check`` checked.

    The verdict per check (``checks``): ``positions`` (every position within its range
    with tolerance 0 on the dense grid, its exact interval extremes and, when given, the
    exported rows), ``limits`` (the other kinds within ``tolerance``), ``defects``
    (``max_defect`` at most ``defect_tolerance``), ``accuracy``
    (``integration_error_relative`` at most ``accuracy_tolerance``); the last two are
    'not applicable' when their numbers are None (the retiming). ``passed`` is True when
    none fails.

    Args:
        check: the check between points of the final trajectory.
        resolves: the re-solves run with tightened bounds.
        time: the verification's wall time [s].
        measured: the method's further measures, by their keys in
            :data:`VERIFICATION_KEYS` (defects, integration error, their tolerances,
            exported position usage, mesh, regularization); the ones not given are None.
    """
    unknown = set(measured) - set(VERIFICATION_KEYS)
    if unknown:
        raise KeyError(f"not verification keys: {sorted(unknown)}")
    record = dict.fromkeys(VERIFICATION_KEYS)
    record.update(worst_limit_usage=check.worst, worst_usage=check.worst_usage,
                  per_interval=check.per_interval, tolerance=check.tolerance,
                  position_tolerance=POSITION_TOLERANCE, resolves=resolves, time=time,
                  **measured)

    def verdict(ok: bool | None) -> str:
        return NOT_APPLICABLE if ok is None else (PASS if ok else FAIL)

    exported = record["exported_position_usage"]
    positions = all(check.passed_kind(k) for k in check.window if k == "position") and (
        exported is None or exported <= 1.0 + POSITION_TOLERANCE)
    limits = all(check.passed_kind(k) for k in check.window if k != "position")
    defects = None if record["max_defect"] is None or record["defect_tolerance"] is None \
        else record["max_defect"] <= record["defect_tolerance"]
    error, tol = record["integration_error_relative"], record["accuracy_tolerance"]
    accuracy = None if tol is None else (error is not None and error <= tol)
    record["checks"] = {"positions": verdict(positions), "limits": verdict(limits),
                        "defects": verdict(defects), "accuracy": verdict(accuracy)}
    record["passed"] = FAIL not in record["checks"].values()
    return record


__all__ = ["FAIL", "NOT_APPLICABLE", "PASS", "POSITION_TOLERANCE", "VERIFICATION_KEYS",
           "PlanResult", "Status", "exported_position_usage", "verification_record"]

"""The loop that checks a method's trajectory between its points, tightens, re-solves."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from planner.check.usage import PER_INTERVAL, TOLERANCE, Check, check_trajectory, format_usage

if TYPE_CHECKING:
    from planner.limits import Limits
    from planner.trajectory import Trajectory


class Resolvable(Protocol):
    """What a method object offers the loop.

    - ``problem``, ``limits``: what is checked against (the effective limits).
    - ``trajectory``: the current solution's trajectory.
    - ``tighten(check)``: lower the method's own bounds where ``check`` found an excess
      (with :meth:`LimitKind.tightened <planner.check.kinds.base.LimitKind.tightened>`),
      returning a few words on what was tightened ('' when it has no bound for the
      kinds exceeded: the loop then stops, failed).
    - ``resolve()``: solve again under the tightened bounds; False when that solve failed
      (the method keeps the failure for its result).
    """

    problem: object
    limits: Limits
    trajectory: Trajectory

    def tighten(self, check: Check) -> str: ...

    def resolve(self) -> bool: ...


@dataclass(eq=False)
class Refinement:
    """Outcome of :func:`check_and_resolve`.

    Attributes:
        check: the check of the last trajectory checked.
        passed: whether it passed.
        resolves: the re-solves run.
        solve_failed: whether the loop ended because a re-solve failed.
        notes: one sentence per round, for the result's notes.
    """

    check: Check
    passed: bool
    resolves: int
    solve_failed: bool = False
    notes: list[str] = field(default_factory=list)


def check_and_resolve(method: Resolvable, max_resolves: int, *,
                      per_interval: int = PER_INTERVAL,
                      tolerance: float = TOLERANCE) -> Refinement:
    """Check ``method.trajectory``; while it fails and re-solves are left, tighten the
    method's bounds and solve again.

    Returns:
        The refinement; ``passed`` False when the check still fails after
        ``max_resolves`` re-solves, or a re-solve failed (``solve_failed``).
    """
    notes: list[str] = []
    for r in range(max_resolves + 1):
        check = check_trajectory(method.trajectory, method.limits, problem=method.problem,
                                 per_interval=per_interval, tolerance=tolerance)
        if check.passed:
            if r:
                notes.append(f"limits between points: met after {r} re-solve(s), worst usage "
                             f"{format_usage(check.worst)} on the grid of {per_interval} steps per "
                             "interval")
            return Refinement(check, True, r, notes=notes)
        if r == max_resolves:
            notes.append(f"limits between points: still exceeded after {r} re-solves "
                         f"({check.describe()})")
            return Refinement(check, False, r, notes=notes)
        what = method.tighten(check)
        if not what:
            notes.append(f"limits between points: {check.describe()}, and the method has "
                         "no bound there to tighten")
            return Refinement(check, False, r, notes=notes)
        notes.append(f"limits between points: round {r + 1}, worst {check.describe()}; "
                     f"tightened {what} and solved again")
        if not method.resolve():
            return Refinement(check, False, r + 1, solve_failed=True, notes=notes)
    raise AssertionError("unreachable")  # the loop returns on its last round

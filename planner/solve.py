"""The one shape of a method object: build, attempt, check and tighten, verify, refine,
result.

Every method object (:class:`~planner.collocation.CollocationSolve` and its FATROP form,
:class:`~planner.retime.RetimeSolve`, :class:`~planner.retime.jerk.method.JerkSolve`)
subclasses :class:`MethodSolve` and fills in a small surface; :meth:`MethodSolve.run` is
the same for all:

1. :meth:`~MethodSolve.prepare`: build what the solves need (an NLP, gridpoints); False
   when the problem cannot be solved whatever the solver does (with a reason kept for
   :meth:`~MethodSolve.outcome`);
2. :meth:`~MethodSolve.first_solve`: the first solve; False when it found no solution;
3. :func:`planner.check.check_and_resolve` over the object (the check between points;
   :meth:`~MethodSolve.tighten` and :meth:`~MethodSolve.resolve` where it fails, at
   most :attr:`~MethodSolve.max_resolves` times);
4. :meth:`~MethodSolve.outcome`: the :class:`~planner.result.PlanResult` of this solve
   (the verification record, the status, the message), solved or not;
5. :meth:`~MethodSolve.refine`: a method that can do better on a finer mesh does it
   there and returns that result (default: the result as it is).

A no-solution is a result, never an exception: ``run`` raises only
:class:`~planner.errors.InputError` for a problem the method cannot take as given.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # annotations only
    from planner.check import Check, Refinement
    from planner.problem import Problem
    from planner.result import PlanResult
    from planner.trajectory import Trajectory


class MethodSolve(ABC):
    """One solve of one problem by one method.

    Attributes:
        problem: the problem; ``limits``: the limits it is checked against.
        progress: called with a dict after each solver iteration or solve (or None).
        notes: what was done, for the result.
        build_time: the wall time of :meth:`prepare` spent building [s].
    """

    def __init__(self, problem: Problem, progress: Callable[[dict], None] | None) -> None:
        self.problem = problem
        self.limits = problem.limits
        self.progress = progress
        self.notes: list[str] = []
        self.build_time = 0.0

    # -- the surface a method fills in ----------------------------------------------
    @property
    @abstractmethod
    def max_resolves(self) -> int:
        """How many re-solves the check between points may ask for."""

    @property
    @abstractmethod
    def trajectory(self) -> Trajectory | None:
        """The trajectory of the last successful solve (None after a failure)."""

    @abstractmethod
    def prepare(self) -> bool:
        """Build what the solves need; False when no solve can help."""

    @abstractmethod
    def first_solve(self) -> bool:
        """The first solve; whether it found a solution."""

    @abstractmethod
    def tighten(self, check: Check) -> str:
        """Lower the method's own bounds where ``check`` found an excess; a few words on
        what was tightened ('' when it has no bound for the kinds exceeded)."""

    def resolve(self) -> bool:
        """Solve again under the tightened bounds; whether that solve succeeded."""
        return self.first_solve()

    @abstractmethod
    def outcome(self, refinement: Refinement | None, solve_time: float) -> PlanResult:
        """The result of this solve: ``refinement`` is the check loop's outcome (None
        when :meth:`prepare` or the first solve failed), ``solve_time`` [s] the wall
        time from the end of :meth:`prepare` to the end of the loop."""

    def refine(self, result: PlanResult) -> PlanResult:
        """A better result on a finer mesh, or ``result`` (the default)."""
        return result

    # -- the one run ----------------------------------------------------------------
    def run_once(self) -> PlanResult:
        """Prepare, solve, check between points (tighten and re-solve while it fails),
        and the outcome, on this object's own mesh or grid."""
        from planner.check import check_and_resolve

        refinement = None
        ready = self.prepare()
        started = time.perf_counter()
        if ready and self.first_solve():
            refinement = check_and_resolve(self, self.max_resolves)
        return self.outcome(refinement, time.perf_counter() - started)

    def run(self) -> PlanResult:
        """:meth:`run_once`, then :meth:`refine`: the result, solved or not."""
        return self.refine(self.run_once())


__all__ = ["MethodSolve"]

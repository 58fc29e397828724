"""The method registry: which method plans a problem, and what each one supports.

One entry per scenario ``method`` (:data:`METHODS`). An entry is a :class:`Method`:
called with a problem it solves it (``method(problem, progress=...) -> PlanResult``),
and :meth:`Method.supports` lists what of the problem it cannot honour as
``(key, reason)`` pairs, empty when it can plan it all. ``planner.plan`` and
``planner check`` both ask :func:`refusals` first: an unsupported combination is an
:class:`~planner.errors.InputError` naming the keys and why, before any solve, and
nothing is dropped silently.

Within an entry, the variants and what each supports:

- ``collocation``: the one transcription (:mod:`planner.collocation`) for every scheme,
  objective, target, obstacle and constraint of :mod:`planner.constraints`; with
  ``collocation.solver: fatrop`` its stage form (:mod:`planner.collocation.fatrop`),
  which supports less (:func:`fatrop_refusals`).
- ``retime``: TOPPRA along the fixed path (:mod:`planner.retime`); under a jerk or
  effort-rate limit the jerk-limited timing of the same path
  (:mod:`planner.retime.jerk.method`), which supports less (:func:`jerk_retime_refusals`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from planner.errors import InputError
from planner.problem import JointTarget, Problem, ToolTarget
from planner.result import PlanResult

Refusal = tuple[str, str]  # (scenario key, why)


class Method:
    """One entry of the registry.

    Args:
        name: the scenario's ``method`` word.
        solve: ``(problem, *, progress) -> PlanResult``.
        supports: ``(problem) -> [(key, reason)]``, empty when it can plan all of it.
    """

    def __init__(self, name: str, solve: Callable[..., PlanResult],
                 supports: Callable[[Problem], list[Refusal]]) -> None:
        self.name = name
        self._solve = solve
        self._supports = supports

    def supports(self, problem: Problem) -> list[Refusal]:
        """What of ``problem`` this method cannot honour: ``[(key, reason)]``."""
        return self._supports(problem)

    def __call__(self, problem: Problem, *,
                 progress: Callable[[dict], None] | None = None) -> PlanResult:
        return self._solve(problem, progress=progress)

    def __repr__(self) -> str:
        return f"Method({self.name!r})"


# -- collocation ----------------------------------------------------------------------

FATROP_SCHEMES = ("trapezoidal",)


def fatrop_refusals(problem: Problem) -> list[Refusal]:
    """What the stage form solved by FATROP does not offer (use solver ipopt for it)."""
    from planner.constraints import active

    key, out = "collocation.solver", []
    if problem.collocation.scheme not in FATROP_SCHEMES:
        out.append((key, f"fatrop supports collocation.scheme {', '.join(FATROP_SCHEMES)} "
                         f"only, got {problem.collocation.scheme} (use solver ipopt for it)"))
    if problem.via:
        out.append((key, "fatrop does not support via points (use solver ipopt)"))
    if not isinstance(problem.goal, JointTarget):
        out.append((key, "fatrop supports joint-space goals only, not tool targets "
                         "(use solver ipopt)"))
    if problem.obstacles:
        out.append((key, "fatrop does not support obstacles (use solver ipopt)"))
    for c in active(problem):
        out.append((key, f"fatrop does not support {c.key or c.name} (use solver ipopt)"))
    return out


def collocation_refusals(problem: Problem) -> list[Refusal]:
    if problem.collocation.solver == "fatrop":
        return fatrop_refusals(problem)
    return []


def solve_collocation(problem: Problem, *,
                      progress: Callable[[dict], None] | None = None) -> PlanResult:
    """:func:`planner.collocation.solve` (IPOPT, or FATROP on the stage form)."""
    from planner.collocation import solve

    return solve(problem, progress=progress)


# -- retiming -------------------------------------------------------------------------

def _at_rest(target) -> bool:
    return all(v is None or not np.any(v) for v in (target.velocities,
                                                     getattr(target, "accelerations", None)))


def jerk_retime_refusals(problem: Problem) -> list[Refusal]:
    """What the jerk-limited timing of a fixed path does not offer."""
    why = "with a jerk or effort-rate limit"
    out = []
    if problem.objective.kind != "minimum_time":
        out.append(("objective", f"{why}, method retime computes the minimum-time timing; "
                                 f"the objective must be minimum_time, not "
                                 f"{problem.objective.kind}"))
    if isinstance(problem.goal, ToolTarget):
        out.append(("goal", f"{why}, a retimed path needs a joint-space goal (positions)"))
    for name, target in (("start", problem.start), ("goal", problem.goal)):
        if isinstance(target, JointTarget) and not _at_rest(target):
            out.append((f"{name}.velocities", f"{why}, a retimed path starts and ends at "
                                              "rest with zero acceleration"))
    if problem.retime.start_speed or problem.retime.end_speed:
        out.append(("retime.start_speed", f"{why}, the retimed path starts and ends at rest"))
    from planner.constraints import active

    for c in active(problem):
        if c.name not in ("jerk", "effort_rate"):
            key = c.key or c.name
            out.append((key, f"{why}, the jerk-limited timing does not support {key} (plan "
                             "without the jerk limit, or with method collocation)"))
    return out


def retime_refusals(problem: Problem) -> list[Refusal]:
    if problem.limits.has_rates:
        return jerk_retime_refusals(problem)
    return []


def solve_retime(problem: Problem, *,
                 progress: Callable[[dict], None] | None = None) -> PlanResult:
    """TOPPRA (imported on the first retiming: it brings toppra and scipy.interpolate,
    which ``import planner`` does not need), or the jerk-limited timing."""
    if problem.limits.has_rates:
        from planner.retime.jerk.method import JerkSolve

        return JerkSolve(problem, progress=progress).run()
    from planner import retime

    return retime.solve(problem, progress=progress)


METHODS: dict[str, Method] = {
    "collocation": Method("collocation", solve_collocation, collocation_refusals),
    "retime": Method("retime", solve_retime, retime_refusals),
}


def select(problem: Problem) -> Method:
    """The registry's entry for ``problem``."""
    return METHODS[problem.method]


def refusals(problem: Problem) -> list[Refusal]:
    """What of ``problem`` its method cannot honour: ``[(key, reason)]``."""
    return select(problem).supports(problem)


def check_supported(problem: Problem) -> None:
    """Raise :class:`~planner.errors.InputError` naming the first key (and every reason)
    when ``problem``'s method cannot honour all of it."""
    wrong = refusals(problem)
    if wrong:
        reasons = "; ".join(dict.fromkeys(reason for _, reason in wrong))
        raise InputError(reasons, file=problem.source or None, key=wrong[0][0])


__all__ = ["METHODS", "Method", "check_supported", "fatrop_refusals", "jerk_retime_refusals",
           "refusals", "select"]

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
from typing import Any

import numpy as np

from planner.errors import InputError
from planner.problem import JointTarget, Problem, ToolTarget
from planner.result import PlanResult

Refusal = tuple[str, str]  # (scenario key, why)


class Method:
    """One entry of the registry.

    Args:
        name: the scenario's ``method`` word.
        solve: ``(problem, *, progress, warm_from) -> PlanResult`` (``warm_from``: a
            nearby problem's result's ``solver_end``, or None).
        supports: ``(problem, **keys) -> [(key, reason)]``, empty when it can plan all of
            it; ``keys`` may rename the keys a choice came from (a command-line flag).
    """

    def __init__(self, name: str, solve: Callable[..., PlanResult],
                 supports: Callable[..., list[Refusal]]) -> None:
        self.name = name
        self._solve = solve
        self._supports = supports

    def supports(self, problem: Problem, **keys: str) -> list[Refusal]:
        """What of ``problem`` this method cannot honour: ``[(key, reason)]``."""
        return self._supports(problem, **keys)

    def __call__(self, problem: Problem, *,
                 progress: Callable[[dict], None] | None = None,
                 warm_from: Any = None) -> PlanResult:
        return self._solve(problem, progress=progress, warm_from=warm_from)

    def __repr__(self) -> str:
        return f"Method({self.name!r})"


# -- collocation ----------------------------------------------------------------------

FATROP_SCHEMES = ("trapezoidal",)


def fatrop_refusals(problem: Problem, *, solver_key: str = "collocation.solver",
                    scheme_key: str = "collocation.scheme") -> list[Refusal]:
    """What the stage form solved by FATROP does not offer: the Hermite–Simpson scheme,
    via points and box obstacles (joint-space or tool goals, sphere, capsule and
    half-space obstacles and every constraint of :mod:`planner.constraints` it plans).

    ``solver_key`` and ``scheme_key`` name where the solver and the scheme were chosen:
    the scenario's keys, or the command-line flags (``--solver``, ``--scheme``: the
    reasons then name the flag, and the scenario file in their sentence)."""
    file = problem.source or None
    flag = solver_key.startswith("--")
    use = "use --solver ipopt" if flag else "use solver ipopt"
    has = f", which {file} has" if flag and file else ""  # the scenario's part, for a flag
    scheme, out = problem.collocation.scheme, []
    if scheme not in FATROP_SCHEMES:
        allowed = ", ".join(FATROP_SCHEMES)
        if flag and not scheme_key.startswith("--"):
            out.append((solver_key, f"fatrop supports the scheme {allowed} only, and "
                                    f"{file or 'the scenario'} has {scheme} ({HS_WHY}; add "
                                    f"--scheme {FATROP_SCHEMES[0]}, or {use})"))
        else:
            out.append((solver_key, f"fatrop supports {scheme_key} {allowed} only, got "
                                    f"{scheme} ({HS_WHY}; {use} for it)"))
    if problem.via:
        out.append((solver_key, f"fatrop does not support via points{has} ({VIA_WHY}; "
                                f"{use})"))
    from planner.geometry import obstacle_kind

    if any(obstacle_kind(o) == "box" for o in problem.obstacles):
        out.append((solver_key, f"fatrop does not support box obstacles{has} ({BOX_WHY}; "
                                f"{use})"))
    return out


# Why the stage form offers neither (docs/collocation.md, benchmarks/RESULTS.md).
HS_WHY = ("in stage form FATROP took 142 to 304 iterations on Hermite-Simpson and failed "
          "at 100 intervals, where IPOPT takes 35 to 42")
VIA_WHY = ("the stage form has one duration, a state shared by its uniform stages, and "
           "via points need a duration per phase")
BOX_WHY = ("the stage form inlines the clearance kernels, and a box's (its smooth "
           "minimum over 28 pairs of features) made one 30-interval plan take 9 minutes "
           "and 3.7 GB, against 40 s with IPOPT")


def collocation_refusals(problem: Problem, **keys: str) -> list[Refusal]:
    if problem.collocation.solver == "fatrop":
        return fatrop_refusals(problem, **keys)
    return []


def solve_collocation(problem: Problem, *,
                      progress: Callable[[dict], None] | None = None,
                      warm_from: Any = None) -> PlanResult:
    """:func:`planner.collocation.solve` (IPOPT, or FATROP on the stage form)."""
    from planner.collocation import solve

    return solve(problem, progress=progress, warm_from=warm_from)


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


def retime_refusals(problem: Problem, **keys: str) -> list[Refusal]:
    if problem.limits.has_rates:
        return jerk_retime_refusals(problem)
    return []


def solve_retime(problem: Problem, *,
                 progress: Callable[[dict], None] | None = None,
                 warm_from: Any = None) -> PlanResult:
    """TOPPRA (imported on the first retiming: it brings toppra and scipy.interpolate,
    which ``import planner`` does not need), or the jerk-limited timing; neither starts
    from a nearby problem's solution (``warm_from`` is noted as not used)."""
    if problem.limits.has_rates:
        from planner.retime.jerk.method import JerkSolve

        result = JerkSolve(problem, progress=progress).run()
    else:
        from planner import retime

        result = retime.solve(problem, progress=progress)
    if warm_from is not None:
        result.notes.append("start: warm_from is not used by method retime")
    return result


METHODS: dict[str, Method] = {
    "collocation": Method("collocation", solve_collocation, collocation_refusals),
    "retime": Method("retime", solve_retime, retime_refusals),
}


def select(problem: Problem) -> Method:
    """The registry's entry for ``problem``."""
    return METHODS[problem.method]


def refusals(problem: Problem, **keys: str) -> list[Refusal]:
    """What of ``problem`` its method cannot honour: ``[(key, reason)]`` (``keys``: as
    :func:`fatrop_refusals` takes them)."""
    return select(problem).supports(problem, **keys)


def check_supported(problem: Problem, **keys: str) -> None:
    """Raise :class:`~planner.errors.InputError` naming the first key (and every reason)
    when ``problem``'s method cannot honour all of it; a key that is a command-line flag
    (``--solver``) is reported without the scenario file."""
    wrong = refusals(problem, **keys)
    if wrong:
        key = wrong[0][0]
        reasons = "; ".join(dict.fromkeys(reason for _, reason in wrong))
        raise InputError(reasons, file=None if key.startswith("--") else problem.source or None,
                         key=key)


__all__ = ["METHODS", "Method", "check_supported", "fatrop_refusals", "jerk_retime_refusals",
           "refusals", "select"]

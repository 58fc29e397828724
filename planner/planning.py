"""One entry point for planning a problem: dispatch to the method, add the baseline.

:func:`plan` returns a :class:`~planner.result.PlanResult` in every case where the
problem is well formed, including when it has no solution (``success`` False, a
:class:`~planner.result.Status` and a message that says why); the CLI turns that into
exit status 3. Only malformed input raises (:class:`~planner.errors.InputError`).
The methods are the entries of the registry :data:`planner.methods.METHODS`: each
says what it supports (``supports(problem) -> [(key, reason)]``, asked before anything
is solved) and solves (``method(problem, progress=...) -> PlanResult``).
"""

from __future__ import annotations

import dataclasses
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from planner.collocation.diagnose import gravity_overloads
from planner.errors import PlannerError
from planner.methods import METHODS, Method, check_supported, select
from planner.problem import Objective, Problem, ToolTarget, reached_at_rest
from planner.result import PlanResult, Status
from planner.skeleton import reach_bound

BASELINE_METHOD = "toppra_straight_line"





def plan(problem: Problem | str | os.PathLike, *,
         progress: Callable[[dict], None] | None = None,
         warm_from: PlanResult | None = None,
         baseline: bool = True) -> PlanResult:
    """Solve ``problem`` with its method; for minimum-time collocation plans that
    succeed, add the TOPPRA baseline along the straight joint line.

    Args:
        problem: the validated problem, or the path of a scenario file to load.
        progress: called with a dict per solver iteration (see ``planner.progress``).
        warm_from: the result of a nearby problem (a replanning loop's last plan): a
            collocation plan with IPOPT and the same NLP structure starts from its
            solution and multipliers (:mod:`planner.collocation.method`); the result is
            checked and certified as any. Its notes say when it could not be used.
        baseline: compute the baseline (False: ``result.baseline`` stays None, for a
            caller that does not use it; the plan itself is the same).

    Returns:
        The result; ``result.success`` says whether it is a solution.

    Raises:
        InputError: the scenario file is wrong, or the problem is inconsistent in a way
            only the solver can tell.
    """
    if isinstance(problem, (str, os.PathLike)):
        from planner.io.scenario import load_scenario

        problem = load_scenario(problem)
    if warm_from is not None and not isinstance(warm_from, PlanResult):
        raise TypeError(f"warm_from: expected a PlanResult, got {type(warm_from).__name__}")
    end = None if warm_from is None else warm_from.solver_end
    result = _plan(problem, progress, end, baseline)
    if warm_from is not None and end is None:
        result.notes.append("start: the result given as warm_from holds no solver end (a "
                            "failed plan, a plan around obstacles, method retime or "
                            "FATROP); solved from the guess")
    model_notes = [n for n in problem.robot.model.notes if n not in result.notes]
    result.notes = [*model_notes, *result.notes]  # what the model's reader could not honour
    return result


def _plan(problem: Problem, progress: Callable[[dict], None] | None,
          warm_from: Any = None, baseline: bool = True) -> PlanResult:
    unreachable = reach_failure(problem)
    if unreachable:
        return PlanResult(success=False, status=Status.UNREACHABLE, message=unreachable,
                          problem=problem, method=problem.method)
    from planner.feasibility import check_rows, sure_failure  # known before solving

    if problem.method == "collocation":  # its input errors come before any failure
        from planner.collocation.validate import validate

        validate(problem)
    check_supported(problem)  # what the method cannot honour is refused, never dropped
    impossible = sure_failure(problem)
    if impossible:
        return PlanResult(success=False, status=Status.INFEASIBLE, message=impossible,
                          problem=problem, method=problem.method)
    check_rows(problem)
    solve = select(problem)
    result = solve(problem, progress=progress, warm_from=warm_from)
    if not result.success and result.status == Status.SOLVER_FAILED:
        result = singular_retry(problem, solve, result, progress)
    if not result.success:
        hint = gravity_hint(problem) or duration_hint(problem, solve, result)
        if hint and "gravity" not in result.message:
            result.message = f"{result.message.rstrip('.')}; {hint}"
        return result
    if baseline and wants_baseline(problem):
        started = time.perf_counter()
        result.baseline = compute_baseline(result)
        result.baseline["time"] = time.perf_counter() - started  # wall time [s]
    return result


def singular_retry(problem: Problem, solve: Method, failed: PlanResult,
                   progress: Callable[[dict], None] | None) -> PlanResult:
    """When a collocation plan with a tool target fails in the solver, and a tool
    target's inverse kinematics is a singular configuration (full reach), plan again
    with that target as those joint positions
    (:func:`~planner.collocation.ik.singular_targets_pinned`): that result when it
    solves (with the original problem and a note), else ``failed``."""
    if problem.method != "collocation" or not any(
            isinstance(t, ToolTarget) for t in (*problem.via, problem.goal)):
        return failed
    from planner.collocation.ik import singular_targets_pinned

    pinned, notes = singular_targets_pinned(problem)
    if pinned is None:
        return failed
    result = solve(pinned, progress=progress)
    if not result.success:
        return failed
    result.notes = [*notes, *result.notes]
    return result


def duration_hint(problem: Problem, solve: Method,
                  failed: PlanResult) -> str:
    """When a collocation plan with a duration (a bound, or fixed for minimum torque)
    fails, plan the fastest motion without it: if that one takes longer, the duration is
    what makes the problem infeasible, and the hint says so."""
    if problem.method != "collocation" or problem.duration is None \
            or failed.status in (Status.LIMITS_BETWEEN_POINTS, Status.INACCURATE,
                                 Status.UNREACHABLE):
        return ""
    free = dataclasses.replace(problem, duration=None, objective=Objective.minimum_time())
    fastest = solve(free)
    if fastest.success and fastest.duration > problem.duration:
        return (f"the duration {problem.duration:g} s is too short: the fastest motion "
                f"within the limits takes {fastest.duration:.4g} s")
    return ""


def wants_baseline(problem: Problem) -> bool:
    """Whether a successful plan of ``problem`` gets the baseline: minimum-time
    collocation plans."""
    return problem.method == "collocation" and problem.objective.kind == "minimum_time"


def compute_baseline(result: PlanResult) -> dict[str, Any]:
    """TOPPRA's minimum time along the straight joint line from the start to the planned
    final positions, under the same limits (the tool's speed and tilt included).

    Returns:
        {'method', 'duration' [s] or None, 'ratio' (planned / baseline) or None} and,
        (added by :func:`plan`) 'time', its wall time [s];
        when the baseline could not be computed, 'error'; 'note' when it is not a
        like-for-like comparison (via points, moving ends).
    """
    out = straight_line_baseline(result.problem, planned_final(result))
    with_ratio(out, result)
    return out


def planned_final(result: PlanResult) -> np.ndarray:
    """The final positions the baseline runs to: the plan's, within the joint ranges."""
    traj, limits = result.trajectory, result.problem.limits
    # the solver meets a bound to its tolerance: a goal on a joint bound may end 1e-11
    # outside it, which the retiming (rightly) refuses as a waypoint
    return np.clip(traj.evaluate(traj.duration).q[0], limits.lower, limits.upper)


def with_ratio(baseline: dict[str, Any], result: PlanResult) -> None:
    """Set ``baseline['ratio']``, planned / baseline duration, where both are known."""
    d = baseline.get("duration")
    if d is not None:
        baseline["ratio"] = result.trajectory.duration / d if d > 0 else None


def straight_line_baseline(problem: Problem, q_final: np.ndarray) -> dict[str, Any]:
    """The baseline of :func:`compute_baseline` from ``problem``'s start to ``q_final``,
    its 'ratio' still None (it needs the plan: :func:`with_ratio`)."""
    out: dict[str, Any] = {"method": BASELINE_METHOD, "duration": None, "ratio": None}
    if not (reached_at_rest(problem.start) and reached_at_rest(problem.goal)):
        out["error"] = "the start or goal is not at rest; the baseline runs from rest to rest"
        return out
    if problem.via:
        out["note"] = "the straight line skips the via points"
    limits = problem.limits
    q_start = np.asarray(problem.start.positions, float)
    if np.allclose(q_final, q_start, rtol=0, atol=1e-9):
        out["error"] = "the plan ends where it starts: there is no straight line to time"
        return out
    try:
        from planner import retime

        base = retime.straight_line(problem.robot, q_start, q_final, limits, problem.retime,
                                    tool_limits=problem.tool_limits)
    except PlannerError as exc:
        out["error"] = str(exc)
        return out
    if not base.success or base.trajectory is None:
        out["error"] = base.message or str(base.status)
        return out
    out["duration"] = base.trajectory.duration
    return out



# -- quick necessary conditions -------------------------------------------------------

def reach_radius(problem: Problem) -> float:
    """An upper bound of the tool's distance from the base origin [m] over the joint
    ranges: the sum of the largest distances between successive frame origins, plus the
    tool's offset from the last (:func:`planner.skeleton.reach_bound`)."""
    return reach_bound(problem.robot.model, problem.limits.lower, problem.limits.upper)


def reach_failure(problem: Problem) -> str:
    """A sentence when a tool target lies beyond :func:`reach_radius`, else ''."""
    radius = reach_radius(problem)
    targets = [("goal", problem.goal)] + [(f"via[{i}]", v) for i, v in enumerate(problem.via)]
    for name, target in targets:
        if isinstance(target, ToolTarget):
            dist = float(np.linalg.norm(target.position))
            if dist > radius:
                return (f"{name}: tool_position {np.round(target.position, 4).tolist()} is "
                        f"{dist:.3g} m from the base, out of reach: the arm reaches at most "
                        f"{radius:.3g} m")
    return ""


def gravity_hint(problem: Problem) -> str:
    """A sentence naming a joint that cannot hold the arm still at the start or goal
    within its effort limit (a likely cause of a failure), else ''."""
    overloads = gravity_overloads(problem)
    return f"{overloads[0]} (effort_scale too low?)" if overloads else ""


__all__ = ["METHODS", "compute_baseline", "planned_final", "straight_line_baseline",
           "wants_baseline", "with_ratio", "gravity_hint", "plan", "reach_failure",
           "reach_radius"]

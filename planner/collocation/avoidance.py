"""A collision-free initial guess, and the choice between ways around an obstacle.

An initial guess that runs through an obstacle often makes IPOPT fail (the clearance
constraints pull the links out in directions that fight each other). When the default
guess (:func:`~planner.collocation.guess.default_guess`) keeps the clearance margin at
every one of its dense samples it is used as it is. Otherwise each phase (start, via
points, goal in joint space) gets a certified collision-free joint path from
:func:`planner.geometry.find_path` (RRT-Connect with shortcuts, every edge certified),
timed as rest-to-rest quintics along its straight pieces (so the guess follows the
certified edges exactly), and that is the guess.

An obstacle can often be passed on either side, and the two ways lead to different
local optima. The search is repeated with further seeds (:data:`SEEDS` in all); every
path that differs from those already tried (by more than :data:`DISTINCT` in the
joint-range-scaled maximum distance between the paths resampled by arc length) is
solved, and the successful plan with the lowest objective is kept. A phase with no
collision-free path found is a failed result (status infeasible) naming the pair that
blocks it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from planner.collocation.guess import Motion, _quintic, default_guess, phase_duration, waypoints
from planner.geometry import find_path, problem_clearances
from planner.problem import Problem
from planner.result import PlanResult, Status

SEEDS = 3  # path searches (ways around the obstacles) tried at most
DISTINCT = 0.15  # scaled distance above which two paths count as different ways
GUESS_SAMPLES = 200  # samples of the default guess checked for clearance
MAX_ITERATIONS = 3000  # RRT-Connect iterations per search
ALTERNATIVE_ITERATIONS = 400  # IPOPT iterations allowed to a further way once one solved


def guess_is_free(problem: Problem, motion: Motion) -> bool:
    """Whether ``motion`` keeps the clearance margin at GUESS_SAMPLES samples."""
    clear = problem_clearances(problem)
    t = np.linspace(0.0, float(np.sum(motion.phase_durations)), GUESS_SAMPLES)
    return bool(np.all(clear.batch(motion.sample(t)[0]) >= problem.clearance))


def path_motion(problem: Problem, phases: list[np.ndarray], notes: list[str]) -> Motion:
    """Rest-to-rest quintics along the straight pieces of each phase's path, each
    piece timed from the limits (:func:`phase_duration`)."""
    robot, lim = problem.robot, problem.limits
    pieces = []  # (phase, q0, q1, duration)
    for k, path in enumerate(phases):
        for a, b in zip(path[:-1], path[1:], strict=True):
            pieces.append((k, a, b, phase_duration(robot, a, b, lim)))
    durations = np.array([sum(d for p, _, _, d in pieces if p == k) for k in range(len(phases))])
    if problem.duration is not None and (problem.objective.kind == "minimum_torque"
                                         or durations.sum() > problem.duration):
        factor = problem.duration / durations.sum()
        pieces = [(p, a, b, d * factor) for p, a, b, d in pieces]
        durations = durations * factor
    starts = np.concatenate([[0.0], np.cumsum([d for *_, d in pieces])])
    n = robot.n

    def sample(t: np.ndarray):
        t = np.clip(np.asarray(t, float), 0.0, starts[-1])
        k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(pieces) - 1)
        q0 = np.array([pieces[i][1] for i in k])
        q1 = np.array([pieces[i][2] for i in k])
        T = np.array([pieces[i][3] for i in k])[:, None]
        s = ((t - starts[k]) / T[:, 0])[:, None]
        zero = np.zeros((len(t), n))
        return _quintic(q0, zero, q1, zero, s, T)

    ends = np.array([phases[0][0]] + [p[-1] for p in phases])
    return Motion(durations, sample, ends, notes)


def _resampled(paths: list[np.ndarray], span: np.ndarray, count: int = 50) -> np.ndarray:
    """The phase paths joined and resampled at ``count`` points equally spaced along
    their (scaled) length."""
    pts = np.vstack([p if i == 0 else p[1:] for i, p in enumerate(paths)]) / span
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    u = np.linspace(0.0, s[-1], count)
    return np.column_stack([np.interp(u, s, pts[:, j]) for j in range(pts.shape[1])])


def avoidance_guesses(problem: Problem) -> tuple[list[Motion], str]:
    """The guesses to try: the default one when it is free, else up to SEEDS distinct
    collision-free paths; and, when there is none, why (else '')."""
    default = default_guess(problem)
    if guess_is_free(problem, default):
        return [default], ""
    clear = problem_clearances(problem)
    pts, notes = waypoints(problem)
    model = problem.robot.model
    span = np.maximum(model.upper() - model.lower(), 1e-9)
    found: list[tuple[list[np.ndarray], np.ndarray, int]] = []
    for seed in range(SEEDS):
        phases = []
        for k in range(len(pts) - 1):
            res = find_path(clear, pts[k], pts[k + 1], margin=problem.clearance, seed=seed,
                            max_iterations=MAX_ITERATIONS, lower=problem.limits.lower,
                            upper=problem.limits.upper)
            if not res.success:
                if seed == 0:
                    return [], _blocked_message(problem, clear, pts[k], pts[k + 1], k,
                                                res.message)
                phases = None
                break
            phases.append(np.asarray(res.waypoints))
        if phases is None:
            continue
        sampled = _resampled(phases, span)
        if any(np.max(np.abs(sampled - other)) < DISTINCT for _, other, _ in found):
            continue
        found.append((phases, sampled, seed))
    motions = []
    for phases, _, seed in found:
        count = sum(len(p) for p in phases)
        motions.append(path_motion(problem, phases, notes + [
            f"guess: the straight guess collides; a collision-free joint path (seed {seed}, "
            f"{count} waypoints) timed along its pieces"]))
    return motions, ""


def _capped(progress, iterations: int):
    """A progress callable that stops IPOPT after ``iterations`` iterations (a further
    way around that converges slowly is not worth the wait once one plan exists)."""
    def watch(info: dict):
        if progress is not None:
            progress(info)
        return info["iteration"] >= iterations
    return watch


def _blocked_message(problem, clear, q0, q1, phase: int, search: str) -> str:
    """Which obstacle blocks which link: the entry that is smallest along the straight
    line of the phase, and what the search said."""
    s = np.linspace(0.0, 1.0, 101)[:, None]
    values = clear.batch(q0 + s * (q1 - q0))
    i, j = np.unravel_index(int(np.argmin(values)), values.shape)
    where = "to the goal" if phase == len(problem.via) else f"to via point {phase + 1}"
    return (f"no collision-free path found {where}: {clear.pairs[j].name} blocks the way "
            f"(clearance {values[i, j]:.3g} m on the straight line, margin "
            f"{problem.clearance:g} m); {search}")


def solve_avoiding(problem: Problem, *,
                   progress: Callable[[dict], None] | None = None) -> PlanResult:
    """Plan ``problem`` (with obstacles) from a collision-free guess; with several ways
    around, the successful plan with the lowest objective (see the module's docstring)."""
    from planner.collocation.method import CollocationSolve

    motions, blocked = avoidance_guesses(problem)
    if not motions:
        return PlanResult(success=False, status=Status.INFEASIBLE, message=blocked,
                          problem=problem, method="collocation",
                          notes=["no collision-free initial path"])
    best, tried = None, []
    for motion in motions:
        watch = progress if best is None else _capped(progress, ALTERNATIVE_ITERATIONS)
        result = CollocationSolve(problem, progress=watch, motion=motion).run()
        tried.append(result)
        if result.success and (best is None or result.objective < best.objective):
            best = result
    chosen = best if best is not None else tried[0]
    if len(tried) > 1:
        values = ", ".join(f"{r.objective:.4g}" if r.success else r.status for r in tried)
        chosen.notes.append(f"avoidance: {len(tried)} ways around the obstacles solved "
                            f"(objectives {values}); the best kept")
        chosen.iterations = sum(r.iterations for r in tried)
        chosen.solve_time = sum(r.solve_time for r in tried)
    return chosen



__all__ = ["avoidance_guesses", "guess_is_free", "path_motion", "solve_avoiding"]

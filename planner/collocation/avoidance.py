"""A collision-free initial guess, and the choice between ways around an obstacle.

An initial guess that runs through an obstacle often makes IPOPT fail (the clearance
constraints pull the links out in directions that fight each other). When the default
guess (:func:`~planner.collocation.guess.default_guess`) keeps the clearance margin at
every one of its dense samples it is used as it is. Otherwise each phase (start, via
points, goal in joint space) gets a certified collision-free joint path from
:func:`planner.geometry.find_path` (RRT-Connect with shortcuts, every edge certified),
followed exactly (the certified edges) and timed as one rest-to-rest quintic in its
length (:func:`path_motion`), and that is the guess.

An obstacle can often be passed on either side, and the two ways lead to different
local optima. The search is repeated with further seeds (:data:`SEEDS` in all); every
path that differs from those already tried (by more than :data:`DISTINCT` in the
joint-range-scaled maximum distance between the paths resampled by arc length) is a
way around. The ways are ordered by what their joints' travels need (the guess's
durations), the clearly slower ones left out, the others ranked by a cheap solve, and
the best solved in full (:func:`solve_avoiding`). When only one way is left, nothing is
ranked: it is solved in full from its guess at once (with IPOPT; from the cheap solve's
solution if that fails). A phase with no collision-free path
found is a failed result (status infeasible) naming the pair that blocks it.

Obstacles that every guess keeps far from the links (:func:`far_obstacles`) are left out
of the NLP; their rows are evaluated on every solution and an obstacle whose rows fall
short is taken in (:class:`~planner.collocation.method.CollocationSolve`, ``left_out``).
Of the obstacles kept, the clearance rows far from active at a solve's start are left
out in the same way (``screen``, :func:`screened`): a solve from a path search's guess
(in full, or at the points only) leaves out each link shape-obstacle and self pair
whose rows all are (the motion's timing shifts along the path), the full solve from the
points-only solution each such row.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from planner.collocation.guess import Motion, _quintic, default_guess, travel_duration, waypoints
from planner.collocation.nlp.clearance import given_point_clearances, given_point_slack
from planner.geometry import find_path, problem_clearances
from planner.model import range_scale
from planner.problem import Problem
from planner.result import PlanResult, Status

SEEDS = 3  # path searches (ways around the obstacles) tried at most
DISTINCT = 0.15  # scaled distance above which two paths count as different ways
GUESS_SAMPLES = 200  # samples of the default guess checked for clearance
MAX_ITERATIONS = 3000  # RRT-Connect iterations per search
ALTERNATIVE_ITERATIONS = 400  # IPOPT iterations allowed to a further way once one solved
GUESS_GAP = 0.10  # see the note above RANK_GAP
# [m] beyond the margin: an obstacle every guess keeps this far from the links is left out
# of the NLP and its rows checked on each solution (far_obstacles); the benchmark's far
# spheres stay 0.24 m or more from the guesses and the plan.
FAR = 0.10


def guess_margin(problem: Problem) -> float:
    """The margin [m] a guess keeps: the problem's, lowered by the slack of a given point
    at the margin (:func:`~planner.collocation.nlp.clearance.given_point_slack`), which
    no path from it could otherwise keep."""
    slack = max((given_point_slack(value, problem.clearance)
                 for _, value in given_point_clearances(problem)), default=0.0)
    return problem.clearance - slack


def guess_is_free(problem: Problem, motion: Motion) -> bool:
    """Whether ``motion`` keeps the clearance margin (:func:`guess_margin`) at
    GUESS_SAMPLES samples."""
    clear = problem_clearances(problem)
    t = np.linspace(0.0, float(np.sum(motion.phase_durations)), GUESS_SAMPLES)
    return bool(np.all(clear.batch(motion.sample(t)[0]) >= guess_margin(problem)))


def path_motion(problem: Problem, phases: list[np.ndarray], notes: list[str]) -> Motion:
    """Each phase's path (a polyline of joint positions) followed exactly, timed as one
    rest-to-rest quintic in its length: the arm does not stop at the path's corners (its
    velocity turns there), which is closer to the optimum than stopping at each. Each
    phase lasts what its joints' travels along the path need (:func:`travel_duration`)."""
    robot = problem.robot
    span = np.maximum(2 * range_scale(robot.model.lower(), robot.model.upper()), 1e-9)
    lengths = []
    for path in phases:
        seg = np.linalg.norm(np.diff(path, axis=0) / span, axis=1)
        lengths.append(np.concatenate([[0.0], np.cumsum(seg)]))
    durations = path_durations(problem, phases)
    if problem.duration is not None and (problem.objective.kind == "minimum_torque"
                                         or durations.sum() > problem.duration):
        durations = durations * (problem.duration / durations.sum())
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    n = robot.n

    def sample(t: np.ndarray):
        t = np.clip(np.asarray(t, float), 0.0, starts[-1])
        k = np.clip(np.searchsorted(starts, t, side="right") - 1, 0, len(phases) - 1)
        q, qd, qdd = (np.zeros((len(t), n)) for _ in range(3))
        for p in np.unique(k):
            sel = k == p
            T = durations[p]
            u = ((t[sel] - starts[p]) / T)[:, None]
            zero = np.zeros((1, 1))
            sig, dsig, ddsig = _quintic(np.zeros((1, 1)), zero, np.ones((1, 1)), zero, u, T)
            L = lengths[p]
            length = sig[:, 0] * L[-1]
            j = np.clip(np.searchsorted(L, length, side="right") - 1, 0, len(L) - 2)
            piece = np.maximum(L[j + 1] - L[j], 1e-12)[:, None]
            a, b = phases[p][j], phases[p][j + 1]
            frac = ((length - L[j])[:, None] / piece).clip(0.0, 1.0)
            slope = (b - a) / piece * L[-1]  # dq / d sigma
            q[sel] = a + frac * (b - a)
            qd[sel] = slope * dsig
            qdd[sel] = slope * ddsig
        return q, qd, qdd

    ends = np.array([phases[0][0]] + [p[-1] for p in phases])
    return Motion(durations, sample, ends, notes)


def path_durations(problem: Problem, phases: list[np.ndarray]) -> np.ndarray:
    """(P,) what each phase's path needs [s] when timed as one rest-to-rest quintic in
    its length: :func:`travel_duration` of its joints' travels along the path (the
    problem's duration not applied). Their sum ranks the ways around
    (:func:`solve_avoiding`)."""
    robot, lim = problem.robot, problem.limits
    return np.array([travel_duration(robot, np.sum(np.abs(np.diff(path, axis=0)), axis=0),
                                     path[len(path) // 2], lim) for path in phases])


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
    collision-free paths, the one its joints' travels say is quickest first; and, when
    there is none, why (else ''). See :func:`ranked_guesses`."""
    ranked, blocked = ranked_guesses(problem)
    return [motion for _, motion in ranked], blocked


def ranked_guesses(problem: Problem) -> tuple[list[tuple[float, Motion]], str]:
    """(estimate [s], guess) of each way to try, by estimate (ties in the order found):
    the default guess alone when it is free (estimate 0), else up to SEEDS distinct
    collision-free paths, each estimated by the sum of its :func:`path_durations` (what
    its joints' travels along it need, the problem's duration not applied); and, when
    there is none, why (else '')."""
    default = default_guess(problem)
    if guess_is_free(problem, default):
        return [(0.0, default)], ""
    clear = problem_clearances(problem)
    pts, notes = waypoints(problem)
    model = problem.robot.model
    span = np.maximum(2 * range_scale(model.lower(), model.upper()), 1e-9)
    found: list[tuple[list[np.ndarray], np.ndarray, int]] = []
    for seed in range(SEEDS):
        phases = []
        for k in range(len(pts) - 1):
            res = find_path(clear, pts[k], pts[k + 1], margin=guess_margin(problem), seed=seed,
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
    ranked = []
    for phases, _, seed in found:
        count = sum(len(p) for p in phases)
        ranked.append((float(np.sum(path_durations(problem, phases))), path_motion(
            problem, phases, notes + [
                f"guess: the straight guess collides; a collision-free joint path (seed "
                f"{seed}, {count} waypoints) followed without stopping at its corners"])))
    return sorted(ranked, key=lambda way: way[0]), ""  # stable: ties in the order found



def far_obstacles(problem: Problem, motions: list[Motion]) -> tuple[int, ...]:
    """Indices of the obstacles that every guess in ``motions`` keeps farther than the
    margin plus :data:`FAR` from every link (its smallest clearance, by the planner's
    smoothed distances, over GUESS_SAMPLES samples of each guess), the nearest obstacle
    excepted: one stays in the NLP, so that the NLP keeps the obstacles' clearance rows
    and the margins the check between points raises on them.
    Their rows are left out of the NLP and checked on each solution instead
    (:class:`~planner.collocation.method.CollocationSolve`, ``left_out``)."""
    clear = problem_clearances(problem)
    count = len(problem.obstacles)
    if clear is None or count < 2 or not motions:
        return ()
    nearest = np.full(count, np.inf)
    which = np.array([-1 if pair.obstacle is None else pair.obstacle for pair in clear.pairs])
    for motion in motions:
        t = np.linspace(0.0, float(np.sum(motion.phase_durations)), GUESS_SAMPLES)
        values = clear.batch(motion.sample(t)[0]).min(axis=0)
        for i in range(count):
            if np.any(which == i):
                nearest[i] = min(nearest[i], float(values[which == i].min()))
    far = [i for i in range(count) if nearest[i] > problem.clearance + FAR]
    if len(far) == count:
        far.remove(int(np.argmin(nearest)))
    return tuple(far)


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
    around, the plan of the most promising one (see the module's docstring).

    The ways come quickest guess first (:func:`ranked_guesses`). When the quickest is the
    only one within :data:`GUESS_GAP` (or the only one), the full problem is solved from
    its guess straight away (IPOPT only): a solve of the clearance at the points only
    first would rank nothing, and the full solve from that solution's start near the
    optimum took more iterations than from the guess (the ball of the obstacle
    benchmark at 30 to 100 intervals: 74-99 against 36-43 with the cheap solve; the
    pillar 99 against 140, and there the cheap solve's way leads to an optimum 2.4e-4
    shorter). Only if that fails does the rest below follow. Otherwise each is first solved
    with the clearance at the collocation points only (a cheap NLP: tens of iterations;
    a further way capped at :data:`ALTERNATIVE_ITERATIONS`), except, once one has
    solved, those whose guess needs more than :data:`GUESS_GAP` longer than the
    quickest's. The ways solved are ranked by that objective, and the full problem (the
    bound between points, the check, mesh refinement) is solved from the points-only
    solution of the best, near its optimum, and of every other way within
    :data:`RANK_GAP` of it; a way that fails hands over to the next.

    The solves are the problem's ``collocation.solver``'s
    (:func:`planner.collocation.method.solve_class`); FATROP reports its iterations after
    a solve, so the cap on a further way does not stop it (its own iteration limit does).
    """
    from planner.collocation.method import CollocationSolve, solve_class, solved_message

    method = solve_class(problem)  # IPOPT's transcription or FATROP's stage form
    ways, blocked = ranked_guesses(problem)
    motions = [motion for _, motion in ways]
    if not motions:
        return PlanResult(success=False, status=Status.INFEASIBLE, message=blocked,
                          problem=problem, method="collocation",
                          notes=["no collision-free initial path"])
    far = far_obstacles(problem, motions) if method is CollocationSolve else ()
    direct = None
    if method is CollocationSolve and (len(ways) == 1 or _much_slower(ways[1][0], ways)):
        direct = _solve_in_full(problem, progress, motions[0], far, len(ways))
        if direct.success:
            return direct
    options = problem.collocation
    points_only = dataclasses.replace(problem, collocation=dataclasses.replace(
        options, clearance_between_points=False)) if options.clearance_between_points \
        else problem
    ranked = []  # (objective or inf, k, the points-only solve)
    spent = 0 if direct is None else direct.iterations
    for k, (estimate, motion) in enumerate(ways):
        if any(np.isfinite(r[0]) for r in ranked) and _much_slower(estimate, ways):
            break  # a way its travels say is much slower (and every one after it)
        watch = progress if k == 0 else _capped(progress, ALTERNATIVE_ITERATIONS)
        first = method(points_only, progress=watch, motion=motion, **left(far),
                       **screened(method, "pairs"))
        first.build()
        att = first.attempt()
        spent += sum(a.iterations for a in first.attempts)  # with any obstacle taken in
        value = first.objective_value(att.solution) if att.success else np.inf
        ranked.append((value, k, first))
    solved = len(ranked)
    ranked = _distinct(sorted(ranked, key=lambda r: (r[0], r[1])), problem)
    best_value = ranked[0][0]
    best, tried = None, []
    for value, k, first in ranked:
        if best is not None and not value < best_value * (1.0 + RANK_GAP):
            break
        if np.isfinite(value):  # from the points-only solution, near the optimum
            sol = first.attempts[-1].solution
            solve = method(problem, progress=progress, guess=first.trajectory,
                           guess_phases=sol.durations, near_start=True,
                           **left(first.left_out), **screened(method, "rows"))
            solve.notes += motions[k].notes + [
                n for n in first.notes if "taken into the NLP" in n] + [
                f"avoidance: solved first with the clearance at the points only "
                f"({first.attempts[-1].iterations} iterations), then from that solution"]
        else:
            solve = method(problem, progress=progress, motion=motions[k], **left(far),
                           **screened(method, "pairs"))
        result = solve.run()
        tried.append(result)
        if result.success and (best is None or result.objective < best.objective):
            best = result
    chosen = best if best is not None else tried[0]
    chosen.iterations = spent + sum(r.iterations for r in tried)
    if chosen.success:  # its message counts every solve made for it
        chosen.message = solved_message(chosen, method.solver_name,
                                        chosen.verification["mesh"]["refinements"] + 1)
    if len(motions) > 1:
        values = ", ".join(f"{v:.4g}" if np.isfinite(v) else "failed"
                           for v, _, _ in sorted(ranked, key=lambda r: r[1]))
        chosen.notes.append(
            f"avoidance: {len(motions)} ways around the obstacles (objectives with the "
            f"clearance at the points only: {values}); {len(tried)} solved in full, the "
            "best kept" + ("" if len(ranked) == solved else
                           f" ({solved - len(ranked)} led to the same solution)")
            + ("" if solved == len(motions) else
               f"; {len(motions) - solved} not solved, their travels needing more than "
               f"{100 * GUESS_GAP:g} % longer than the quickest way's"))
    if direct is not None:
        chosen.notes.append(f"avoidance: the solve in full from the guess failed "
                            f"({direct.status}); solved as below instead")
    if far:
        chosen.notes.append(_far_note(far, problem))
    if len(tried) > 1:
        chosen.solve_time = sum(r.solve_time for r in tried)
    return chosen


def _solve_in_full(problem: Problem, progress: Callable[[dict], None] | None,
                   motion, far: tuple[int, ...], ways: int) -> PlanResult:
    """The full problem (the bound between points, the check, mesh refinement) solved
    from ``motion``, the guess of the only way to solve, with IPOPT (far obstacles and
    the clearance rows far from active left out, as in :func:`solve_avoiding`)."""
    from planner.collocation.method import CollocationSolve

    solve = CollocationSolve(problem, progress=progress, motion=motion, **left(far),
                             **screened(CollocationSolve, "pairs"))
    result = solve.run()
    if not result.success:
        return result
    result.notes += motion.notes
    if ways > 1:
        result.notes.append(
            f"avoidance: {ways} ways around the obstacles; the quickest solved in full "
            f"from its guess, the others' travels needing more than {100 * GUESS_GAP:g} % "
            "longer")
    else:
        result.notes.append("avoidance: solved in full from the guess")
    if far:
        result.notes.append(_far_note(far, problem))
    return result


def _much_slower(estimate: float, ways: list) -> bool:
    """Whether a way whose guess needs ``estimate`` [s] needs more than GUESS_GAP longer
    than the quickest of ``ways`` (:func:`ranked_guesses`' order)."""
    return estimate > ways[0][0] * (1.0 + GUESS_GAP)


def _far_note(far: tuple[int, ...], problem: Problem) -> str:
    return (f"clearance: {len(far)} of {len(problem.obstacles)} obstacles farther than "
            f"{FAR:g} m beyond the margin from every guess left out of the NLP; their rows "
            "(at the points and between them) evaluated on every solution instead, and an "
            "obstacle taken in where they did not hold")


def left(indices: tuple[int, ...]) -> dict:
    """The ``left_out`` argument of a method that takes it (none when empty: FATROP's
    stage form does not)."""
    return {"left_out": indices} if indices else {}


def screened(method, by: str) -> dict:
    """The ``screen`` argument of a method that takes it (IPOPT's transcription; FATROP's
    stage form keeps every row): the clearance rows far from active at the start left
    out of the NLP, by 'rows' or by 'pairs' (see
    :func:`~planner.collocation.nlp.clearance.screened_rows`)."""
    from planner.collocation.method import CollocationSolve

    return {"screen": by} if method is CollocationSolve else {}


RANK_GAP = 0.01  # ways within this fraction of the best points-only objective are solved
# Ways whose guess (:func:`ranked_guesses`) needs more than this fraction longer than the
# quickest one's are not solved once one way has: on the obstacle benchmark's ball, the
# pillar, the pin and the shipped scenarios, two ways either led to the same points-only
# optimum or the quicker guess to the better one (ball: guesses 1.15 and 1.99 s, optima
# 0.710 and 1.185 s); ways within it (the fixture's, 1.14 to 1.27 s) are all solved.
SAME_SOLUTION = 1e-3  # scaled joint distance below which two solutions are one way


def _distinct(ranked: list, problem: Problem) -> list:
    """``ranked`` without the ways whose points-only solution is that of a way before
    them (two different paths often lead to the same local optimum)."""
    model = problem.robot.model
    span = np.maximum(2 * range_scale(model.lower(), model.upper()), 1e-9)
    kept = []
    for entry in ranked:
        value, _, solve = entry
        if np.isfinite(value):
            q = solve.attempts[-1].solution.q / span
            if any(np.isfinite(v) and np.max(np.abs(q - s.attempts[-1].solution.q / span))
                   < SAME_SOLUTION for v, _, s in kept):
                continue
        kept.append(entry)
    return kept


__all__ = ["avoidance_guesses", "guess_is_free", "path_durations", "path_motion", "ranked_guesses",
           "solve_avoiding"]

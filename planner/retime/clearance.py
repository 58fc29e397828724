"""The fixed path of a retiming must keep the clearance margin along its whole length:
the timing cannot change where the path goes, so a path that collides is refused before
any timing, with where (path parameter, joint positions), which link and which obstacle.

The spline is sampled at :data:`PER_SEGMENT` + 1 points per waypoint segment (both
ends included), and the clearance between consecutive samples is certified: over a step
of length ``ds`` in s, joint i travels at most
``D_i = ds |q_i^(1)| + ds^2 / 2 |q_i^(2)| + ds^3 / 6 |q_i^(3)|`` (derivatives in s at the
step's start: the Taylor expansion of the cubic's derivative, exact on a cubic piece;
the steps never straddle a knot), so every entry stays at least ``(c_0 + c_1 - W D) / 2``
on the step (``W`` the entry's speed weights, :attr:`Clearances.speed_weights`; the
bound of :mod:`planner.collocation.nlp.clearance`). A step whose bound is below the
margin is halved, up to :data:`MAX_HALVINGS` times; a path is accepted only if every
step is certified. The timed trajectory is then checked again on the dense grid of the
check between points, 41 samples per TOPPRA interval.

The distances are the exact ones (what the check between points measures), not the
smoothed ones the collocation's NLP uses: a path from a point exactly at the margin
(accepted as a start, goal or via point) is then accepted as well. The bound holds for
them as it does for the smoothed ones: an exact distance moves no faster than the
link's points do.
"""

from __future__ import annotations

import numpy as np

from planner.geometry import problem_clearances

PER_SEGMENT = 200  # samples of the path per segment between waypoints


MAX_HALVINGS = 12  # a step not certified is halved at most this many times
TOLERANCE = 1e-4  # [m]: the certified bound may fall this far below the margin


def path_clearance_failure(problem, path) -> str:
    """A sentence saying where ``path`` (a :class:`~planner.retime.path.JointPath`) comes
    closer to an obstacle than the margin, or cannot be certified not to, or ''."""
    clear = problem_clearances(problem, exact=True)
    if clear is None or clear.size == 0:
        return ""
    knots = np.asarray(path.knots, float)
    s = np.unique(np.concatenate([np.linspace(a, b, PER_SEGMENT + 1)
                                  for a, b in zip(knots[:-1], knots[1:], strict=True)]))
    q = path(s)
    values = clear.batch(q)
    k, j = np.unravel_index(int(np.argmin(values)), values.shape)
    if values[k, j] < problem.clearance:
        return _message(problem, clear, path, "the path collides", float(s[k]), q[k], int(j),
                        float(values[k, j]))
    worst = _uncertified_step(problem, clear, path, s, values)
    if worst is None:
        return ""
    s_bad, j, value, collides = worst
    what = "the path collides" if collides else "the path cannot be shown clear"
    kind = "clearance" if collides else "lower bound between samples"
    return _message(problem, clear, path, what, s_bad, path(np.array([s_bad]))[0], j, value,
                    kind)


def _travel(path, s0: np.ndarray, ds: np.ndarray) -> np.ndarray:
    """Upper bounds (steps, n) of each joint's travel over the steps [s0, s0 + ds]."""
    d1, d2, d3 = (np.abs(path(s0, order)) for order in (1, 2, 3))
    ds = ds[:, None]
    return ds * d1 + ds**2 / 2 * d2 + ds**3 / 6 * d3


def _uncertified_step(problem, clear, path, s: np.ndarray, values: np.ndarray):
    """None when every step between the samples ``s`` is certified (halving the steps
    that are not, up to MAX_HALVINGS times); else (s, entry, value, collides) of the
    worst: a sample found below the margin, or the lowest bound left."""
    margin = problem.clearance - TOLERANCE
    W = clear.speed_weights
    s0, s1, c0, c1 = s[:-1], s[1:], values[:-1], values[1:]
    for _ in range(MAX_HALVINGS + 1):
        bound = 0.5 * (c0 + c1 - _travel(path, s0, s1 - s0) @ W.T)
        bad = np.any(bound < margin, axis=1)
        if not np.any(bad):
            return None
        last = (s0[bad], bound[bad])
        s0, s1, c0, c1 = s0[bad], s1[bad], c0[bad], c1[bad]
        mid = 0.5 * (s0 + s1)
        cm = clear.batch(path(mid))
        if np.any(cm < problem.clearance):  # a sample inside a step collides
            k, j = np.unravel_index(int(np.argmin(cm)), cm.shape)
            return float(mid[k]), int(j), float(cm[k, j]), True
        s0, s1 = np.concatenate([s0, mid]), np.concatenate([mid, s1])
        c0, c1 = np.concatenate([c0, cm]), np.concatenate([cm, c1])
    starts, bounds = last
    k, j = np.unravel_index(int(np.argmin(bounds)), bounds.shape)
    return float(starts[k]), int(j), float(bounds[k, j]), False


def _message(problem, clear, path, what: str, s: float, q: np.ndarray, j: int,
             value: float, kind: str = "clearance") -> str:
    seg = path.segment_of(float(s))
    pair = clear.pairs[j].name.replace(" vs ", " comes too close to ")
    joints = ", ".join(f"{x:.4g}" for x in q)
    return (f"{what}: at s = {s:.4f} (between waypoints {seg} and {seg + 1}, "
            f"joint positions [{joints}]) {pair} ({kind} {value:.4g} m, margin "
            f"{problem.clearance:g} m); add waypoints around it or plan with method "
            f"collocation")


__all__ = ["MAX_HALVINGS", "PER_SEGMENT", "TOLERANCE", "path_clearance_failure"]

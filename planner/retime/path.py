r"""The geometric path that TOPPRA times: a spline through joint waypoints.

The path parameter ``s`` runs from 0 at the first waypoint to 1 at the last. Waypoint
``k`` sits at ``s_k`` proportional to the cumulative velocity-weighted chord length

.. math:: \ell_k = \sum_{m<k} \lVert (q_{m+1} - q_m) \oslash v \rVert_2 ,

where ``v`` is the joint velocity limit (1 where there is none): each joint's step is
measured in the seconds it takes at full speed, so revolute [rad] and prismatic [m]
joints weigh alike. Through these knots runs the not-a-knot cubic spline (a straight line
for two waypoints, a parabola for three), so ``q(s)`` is a piecewise cubic with continuous
``q'`` and ``q''``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

from planner.errors import InputError
from planner.limits import Limits


@dataclass(frozen=True, eq=False)
class JointPath:
    """A geometric path ``q(s)``, ``s`` in [0, 1].

    Attributes:
        poly: vector-valued piecewise polynomial in ``s`` (scipy PPoly), value shape (n,).
        knots: path parameter of each waypoint, shape (K,), knots[0] = 0, knots[-1] = 1.
        waypoints: the waypoints [rad or m], shape (K, n).
    """

    poly: PPoly
    knots: np.ndarray
    waypoints: np.ndarray

    @property
    def n(self) -> int:
        return int(self.waypoints.shape[1])

    def __call__(self, s, order: int = 0) -> np.ndarray:
        """``d^order q / ds^order`` at ``s`` (shape (N,)), shape (N, n)."""
        poly = self.poly if order == 0 else self.poly.derivative(order)
        return poly(np.atleast_1d(np.asarray(s, float)))

    def segment_of(self, s: float) -> int:
        """Index k of the waypoint segment [knots[k], knots[k+1]] that holds ``s``."""
        return int(np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0,
                           len(self.knots) - 2))


def build_path(waypoints, limits: Limits, joint_names: tuple[str, ...]) -> tuple[JointPath, list]:
    """The spline through the waypoints (see the module docstring).

    Args:
        waypoints: joint positions [rad or m], shape (K, n), K >= 2.
        limits: the limits in force (position range and velocity weights).
        joint_names: names of the joints, for messages.

    Returns:
        (path, notes): the path and what was done to the input (repeated waypoints
        dropped).

    Raises:
        InputError: wrong shape, non-finite values, a waypoint outside the joint range,
            or a path of zero length.
    """
    n = len(joint_names)
    try:
        wp = np.asarray(waypoints, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"waypoints must be numbers, shape (K, {n}): {exc}",
                         key="path") from None
    if wp.ndim != 2 or wp.shape[1] != n or wp.shape[0] < 2:
        raise InputError(f"waypoints must have shape (K, {n}) with K >= 2 (start and goal "
                         f"included), got shape {wp.shape}", key="path")
    if limits.n != n:
        raise InputError(f"limits are for {limits.n} joints, the robot has {n}", key="limits")
    if not np.all(np.isfinite(wp)):
        k = int(np.argwhere(~np.isfinite(wp))[0, 0])
        raise InputError(f"waypoint {k} has a non-finite value: {wp[k].tolist()}",
                         key=f"path[{k}]")
    for k, q in enumerate(wp):
        outside = ~limits.contains(q)
        if np.any(outside):
            j = int(np.argmax(outside))
            raise InputError(
                f"waypoint {k} puts joint {joint_names[j]} at {q[j]:.6g}, outside its range "
                f"[{limits.lower[j]:.6g}, {limits.upper[j]:.6g}]", key=f"path[{k}]")
    weight = np.where(np.isfinite(limits.velocity), limits.velocity, 1.0)
    step = np.linalg.norm(np.diff(wp, axis=0) / weight, axis=1)
    scale = max(float(np.max(np.abs(wp))), 1.0)
    keep = np.concatenate([[True], step > 1e-12 * scale])
    notes = []
    if not np.all(keep):
        notes.append(f"dropped {int(np.sum(~keep))} waypoint(s) equal to the one before")
        wp = wp[keep]
        step = step[step > 1e-12 * scale]
    if len(wp) < 2:
        raise InputError("the path has zero length: every waypoint is the same point "
                         f"{wp[0].tolist()}", key="path")
    knots = np.concatenate([[0.0], np.cumsum(step)]) / np.sum(step)
    knots[-1] = 1.0
    spline = CubicSpline(knots, wp, bc_type="not-a-knot", axis=0)
    poly = PPoly(spline.c, spline.x, extrapolate=False)
    return JointPath(poly, knots, wp), notes


def joint_extrema(path: JointPath, j: int) -> np.ndarray:
    """Path parameters where joint j is stationary (q_j'(s) = 0) inside (0, 1), sorted."""
    c = path.poly.c[:, :, j]
    dpoly = PPoly(c, path.poly.x).derivative()
    roots = np.atleast_1d(dpoly.roots(extrapolate=False, discontinuity=False))
    roots = roots[np.isfinite(roots)]
    return np.sort(roots[(roots > 0.0) & (roots < 1.0)])


def position_range_failure(path: JointPath, limits: Limits,
                           joint_names: tuple[str, ...]) -> str:
    """The spline must stay in every joint's range between the waypoints (the timing
    cannot change where the path goes), checked exactly at the joints' turning points:
    a sentence naming the joint, the path parameter and the segment where it does not,
    else ''."""
    for j, name in enumerate(joint_names):
        s = joint_extrema(path, j)
        if s.size == 0:
            continue
        qj = path(s)[:, j]
        over = np.maximum(qj - limits.upper[j], limits.lower[j] - qj)
        k = int(np.argmax(over))
        if over[k] > 0:
            seg = path.segment_of(float(s[k]))
            return (f"the spline through the waypoints takes joint {name} to {qj[k]:.6g} at "
                    f"s = {s[k]:.4f} (between waypoints {seg} and {seg + 1}), outside its "
                    f"range [{limits.lower[j]:.6g}, {limits.upper[j]:.6g}]; add waypoints there")
    return ""


def make_gridpoints(path: JointPath, count: int | None) -> np.ndarray:
    """Path gridpoints in [0, 1]: every waypoint knot, and the intervals shared among the
    segments in proportion to their length (at least one each).

    Args:
        path: the path.
        count: number of gridpoints, or None for ``max(201, 50 * segments + 1)``: TOPPRA's
            minimum time converges like 1/N and is then within about 0.05 % (straight
            line) to 0.5 % (a spline through 5 waypoints) of its limit on Chula 2 and the
            PUMA 560 (measured against 1601 gridpoints).

    Raises:
        InputError: fewer gridpoints than waypoints.
    """
    seg = np.diff(path.knots)
    if count is None:
        count = max(201, 50 * len(seg) + 1)
    if int(count) != count or count < len(seg) + 1:
        raise InputError(f"gridpoints must be an integer of at least the number of "
                         f"waypoints ({len(seg) + 1}), got {count}", key="retime.gridpoints")
    total = int(count) - 1
    share = seg * total
    per = np.maximum(np.floor(share).astype(int), 1)
    while per.sum() > total:
        per[np.argmax(np.where(per > 1, per - share, -np.inf))] -= 1
    while per.sum() < total:
        per[np.argmax(share - per)] += 1
    parts = [np.linspace(a, b, m + 1)[:-1] for a, b, m in zip(path.knots[:-1], path.knots[1:],
                                                             per, strict=True)]
    return np.concatenate(parts + [[1.0]])

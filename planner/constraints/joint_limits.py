r"""The joint limits: the position range, and the |velocity|, |acceleration| and
|effort| bounds of every joint (``Problem.limits``: the model's limits times the
scenario's scales). Every problem has them.

Each is a :class:`~planner.constraints.base.Constraint` of ``place = 'state'``: a bound
of one quantity of the motion at each collocation point. The collocation enforces it as
a bound of the point's own variable (``q``, ``qd``, ``qdd``: IPOPT's variable bounds) or,
for the effort, as the bounds of the point's inverse-dynamics rows (``tau =
RNEA(q, qd, qdd)``, which the transcription always has); :meth:`JointLimit.point_bounds`
gives those bounds for a fraction of the limit. With ``collocation.interior_bounds`` the
velocity, acceleration and effort also bound the inner Bernstein coefficients of each
interval's polynomial (``interior``). The retiming hands the velocity, acceleration and
effort to TOPPRA as its joint rows (``timed``: :mod:`planner.retime.coefficients`); the
position range is a property of the fixed path there (:meth:`PositionLimit.path_failure`).

Position usage is ``|q - mid| / half-range`` (1 at a bound); the others are
``|x| / bound`` (0 where a joint has no bound: infinite acceleration limits).

The position range is a hard stop: its tolerance is 0, and on a dense grid each
interval's usage includes the exact extremes of its position polynomial (at the roots of
its derivative), so a pass holds at every instant, the exported samples included.
"""

from __future__ import annotations

import numpy as np

from planner.constraints.base import Constraint, register_constraint
from planner.model import range_middle

# The position ranges are enforced this fraction of the half-range inside the range at
# the collocation points: IPOPT may end up to about 1e-8 (scaled) past a bound it meets,
# and a range is a hard stop for the check (tolerance 0).
POSITION_MARGIN = 1e-6


class JointLimit(Constraint):
    """A joint limit: a bound of ``variable`` (``'q'``, ``'qd'``, ``'qdd'`` or ``'tau'``)
    of every joint at every point.

    Attributes (besides :class:`Constraint`'s):
        variable: the bounded quantity of a point.
        interior: whether the inner Bernstein coefficients of each interval's polynomial
            of it are bounded too (with ``collocation.interior_bounds``).
        timed: whether the retiming hands it to TOPPRA as a joint limit.
    """

    place = "state"
    order = 0
    variable = "q"
    interior = False
    timed = False

    def applies_to(self, problem) -> bool:
        return True

    def bound(self, limits) -> np.ndarray:
        """The bound per joint in ``limits`` (+inf for a joint without)."""
        return getattr(limits, self.name)

    def point_bounds(self, problem, factor: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` of the quantity at points where the fraction ``factor``
        ((places, n)) of the limit is enforced, in the quantity's units."""
        b = self.bound(problem.limits) * np.asarray(factor, float)
        return -b, b

    def report_line(self, problem, worst):  # the report's per-joint table shows them
        return ""


class PositionLimit(JointLimit):
    name = "position"
    unit_word = "range"
    tolerance = 0.0
    key = "limits (position range)"

    def point_bounds(self, problem, factor):
        lim = problem.limits
        mid, half = range_middle(lim.lower, lim.upper)  # (no bound: a continuous joint)
        half = np.where(np.isfinite(half),
                        half * np.asarray(factor, float) * (1.0 - POSITION_MARGIN), np.inf)
        return mid - half, mid + half

    def path_failure(self, problem, path):
        from planner.retime.path import position_range_failure  # the retiming sits above

        return position_range_failure(path, problem.limits, problem.robot.joint_names)

    def usage(self, samples, ctx, grid=None):
        lim = ctx.limits
        mid, half = range_middle(lim.lower, lim.upper)  # a continuous joint: usage 0
        u = np.abs(samples.q - mid) / half
        if grid is None:
            return u
        window = grid.window(u).copy()
        extreme, where = interval_extremes(grid.trajectory.q_poly, mid)  # (N, n) each
        ue = np.abs(extreme - mid) / half
        k = np.clip(np.rint(where * grid.per_interval).astype(int), 0, grid.per_interval)
        rows, cols = np.indices(ue.shape)
        window[rows, k, cols] = np.maximum(window[rows, k, cols], ue)
        return window.reshape(u.shape)


def interval_extremes(poly, center: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per interval and component of a vector-valued PPoly: among its critical points
    inside the interval (real roots of the derivative), the value farthest from
    ``center`` (shape (n,)), and where it lies as a fraction of the interval; the left
    end's value (fraction 0) where there is none. Shapes (N, n)."""
    c = poly.c  # (degree + 1, N, n), highest power first
    h = np.diff(poly.x)
    deg, N, n = c.shape[0] - 1, c.shape[1], c.shape[2]
    value = c[-1].copy()
    frac = np.zeros((N, n))
    if deg < 2:
        return value, frac
    dc = (c[:-1] * np.arange(deg, 0, -1)[:, None, None]).reshape(deg, -1)  # (deg, N n)
    scale = np.max(np.abs(dc), axis=0)
    # the leading coefficient of each derivative: the first of full degree (relative
    # 1e-9), else the first that is not negligible (1e-12); a zero derivative has none
    full = np.abs(dc[0]) > 1e-9 * scale
    first = np.where(full, 0, np.argmax(np.abs(dc) > 1e-12 * scale, axis=0))
    first[scale == 0] = deg - 1
    cand = np.full((N * n, deg - 1), np.nan)
    for f in range(deg - 1):  # the roots of each degree m: batched companion matrices
        cols = np.flatnonzero(first == f)
        if not cols.size:
            continue
        m = deg - 1 - f
        comp = np.zeros((cols.size, m, m))
        comp[:, 0, :] = -(dc[f + 1:, cols] / dc[f, cols]).T
        comp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
        cand[cols, :m] = np.linalg.eigvals(comp).real
    # any point inside an interval is a fair sample: the real parts of the roots (even of
    # a nearly double, complex pair) are evaluated, never trusted
    cand = cand.reshape(N, n, -1)
    inside = (cand > 0.0) & (cand < h[:, None, None])
    x = np.where(inside, cand, 0.0)
    vals = np.zeros_like(x)
    for p_ in range(deg + 1):
        vals = vals * x + c[p_][:, :, None]
    dist = np.where(inside, np.abs(vals - center[None, :, None]), -np.inf)
    best = np.argmax(dist, axis=2)
    has = np.any(inside, axis=2)
    pick = np.take_along_axis(vals, best[..., None], axis=2)[..., 0]
    where = np.take_along_axis(x, best[..., None], axis=2)[..., 0] / h[:, None]
    value = np.where(has, pick, value)
    frac = np.where(has, where, frac)
    return value, frac


class BoundLimit(JointLimit):
    """``|x| / bound`` for the samples' field ``field`` and the limits' ``name``."""

    interior = True
    timed = True

    def __init__(self, name: str, field: str, order: int) -> None:
        self.name = name
        self.field = field
        self.variable = field
        self.order = order
        self.key = f"limits ({name})"
        self.unit_word = f"{name} limit"

    def usage(self, samples, ctx, grid=None):
        bound = getattr(ctx.limits, self.name)
        value = np.abs(getattr(samples, self.field))
        with np.errstate(invalid="ignore"):
            return np.where(np.isfinite(bound), value / bound, 0.0)


POSITION = register_constraint(PositionLimit())
VELOCITY = register_constraint(BoundLimit("velocity", "qd", 1))
ACCELERATION = register_constraint(BoundLimit("acceleration", "qdd", 2))
EFFORT = register_constraint(BoundLimit("effort", "tau", 3))

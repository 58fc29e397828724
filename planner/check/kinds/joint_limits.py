"""The joint limits: position range, and |velocity|, |acceleration|, |effort| bounds.

Position usage is ``|q - mid| / half-range`` (1 at a bound); the others are
``|x| / bound`` (0 where a joint has no bound: infinite acceleration limits).

The position range is a hard stop: its tolerance is 0, and on a dense grid each
interval's usage includes the exact extremes of its position polynomial (at the roots of
its derivative), so a pass holds at every instant, the exported samples included.
"""

from __future__ import annotations

import numpy as np

from planner.check.kinds.base import LimitKind, register
from planner.model import range_middle


class PositionLimit(LimitKind):
    name = "position"
    unit_word = "range"
    tolerance = 0.0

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
    lead = dc[0]
    scale = np.max(np.abs(dc), axis=0)
    full = np.abs(lead) > 1e-9 * scale  # of full degree: batched companion matrices
    cand = np.full((N * n, deg - 1), np.nan)
    if np.any(full):
        m = deg - 1
        comp = np.zeros((int(full.sum()), m, m))
        comp[:, 0, :] = -(dc[1:, full] / lead[full]).T
        comp[:, np.arange(1, m), np.arange(m - 1)] = 1.0
        cand[full] = np.linalg.eigvals(comp).real
    for k in np.flatnonzero(~full & (scale > 0)):  # lower degree: one at a time
        nz = np.flatnonzero(np.abs(dc[:, k]) > 1e-12 * scale[k])
        if nz.size and nz[0] < deg - 1:
            r = np.roots(dc[nz[0]:, k]).real
            cand[k, :len(r)] = r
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


class BoundLimit(LimitKind):
    """``|x| / bound`` for the samples' field ``field`` and the limits' ``name``."""

    def __init__(self, name: str, field: str) -> None:
        self.name = name
        self.field = field
        self.unit_word = f"{name} limit"

    def usage(self, samples, ctx, grid=None):
        bound = getattr(ctx.limits, self.name)
        value = np.abs(getattr(samples, self.field))
        with np.errstate(invalid="ignore"):
            return np.where(np.isfinite(bound), value / bound, 0.0)


POSITION = register(PositionLimit())
VELOCITY = register(BoundLimit("velocity", "qd"))
ACCELERATION = register(BoundLimit("acceleration", "qdd"))
EFFORT = register(BoundLimit("effort", "tau"))

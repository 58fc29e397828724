"""The jerk and effort-rate limits: ``|qddd| / bound`` and ``|d tau/dt| / bound``.

Both apply only when the limits in force carry them (``Limits.jerk``,
``Limits.effort_rate``). The jerk is the exact derivative of the trajectory's
acceleration polynomials, each interval evaluated on its own piece, so both one-sided
values of a jerk step at a breakpoint are samples. The effort rate is the exact time
derivative of the inverse dynamics along the motion
(:func:`planner.jerk.usage.effort_rate_batch`), with that jerk. Usage is 0 for a joint
without a bound (+inf).
"""

from __future__ import annotations

import numpy as np

from planner.check.kinds.base import LimitKind, register


def _fraction(value: np.ndarray, bound: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isfinite(bound), np.abs(value) / bound, 0.0)


def grid_jerk(grid) -> np.ndarray:
    """The jerk at the grid's samples, shape (samples, n) [rad/s^3 or m/s^3]."""
    if grid is None:
        raise ValueError("the jerk is measured on the dense grid of a trajectory only")
    return grid.evaluate(grid.trajectory.qdd_poly.derivative())


class JerkLimit(LimitKind):
    name = "jerk"
    unit_word = "jerk limit"

    def applies(self, ctx):
        return getattr(ctx.limits, "jerk", None) is not None

    def usage(self, samples, ctx, grid=None):
        return _fraction(grid_jerk(grid), ctx.limits.jerk)


class EffortRateLimit(LimitKind):
    name = "effort_rate"
    unit_word = "effort-rate limit"

    def applies(self, ctx):
        return getattr(ctx.limits, "effort_rate", None) is not None

    def usage(self, samples, ctx, grid=None):
        from planner.jerk.usage import effort_rate_batch  # CasADi, built once per robot

        rate = effort_rate_batch(ctx.robot, samples.q, samples.qd, samples.qdd, grid_jerk(grid))
        return _fraction(rate, ctx.limits.effort_rate)


JERK = register(JerkLimit())
EFFORT_RATE = register(EffortRateLimit())

r"""The jerk limit ``|qddd_i| <= J_i`` per joint (``limits.jerk``, ``limits.jerk_scale``
or the model's ``limits.jerk``).

In the collocation the acceleration is a state at every point and the jerk is the
derivative of each interval's acceleration polynomial: constant on an interval for the
trapezoidal scheme (the jerk a piecewise-constant control, integrated exactly by the
scheme's equations), linear for Hermite–Simpson. The rows are the jerk at both ends of
each interval over ``J`` (one value when it is constant), so the bound holds at every
instant (``between = 'bounded'``). The check measures the exact derivative of the
trajectory's acceleration polynomials, each interval on its own piece, so both one-sided
values of a jerk step at a breakpoint are samples. Usage is 0 for a joint without a
bound (+inf).
"""

from __future__ import annotations

import numpy as np

from planner.constraints.base import JointBound, bound_fraction, register_constraint


def grid_jerk(grid) -> np.ndarray:
    """The jerk at the grid's samples, shape (samples, n) [rad/s^3 or m/s^3]."""
    if grid is None:
        raise ValueError("the jerk is measured on the dense grid of a trajectory only")
    return grid.evaluate(grid.trajectory.qdd_poly.derivative())


def jerk_values(scheme) -> int:
    """How many jerk values :func:`interval_jerks` gives for ``scheme``: 1 where its
    acceleration is linear on an interval (the jerk constant), 2 where it is quadratic."""
    degree = len(scheme.acceleration_coefficients(0.0, 0.0, 0.0, 1.0)) - 1
    return 1 if degree == 1 else 2


def interval_jerks(scheme, start, mid, end, h) -> list:
    """The jerk of one interval's acceleration polynomial at its start and (when it is
    not constant) its end: a list of one or two columns of n."""
    acc = scheme.acceleration_coefficients(start[2], None if mid is None else mid[2],
                                           end[2], h)
    if len(acc) == 2:
        return [acc[1]]
    return [acc[1], acc[1] + 2 * acc[2] * h]


class JerkLimit(JointBound):
    name = "jerk"
    unit_word = "jerk limit"
    key = "limits.jerk"
    place = "interval"
    between = "bounded"

    def usage(self, samples, ctx, grid=None):
        return bound_fraction(grid_jerk(grid), ctx.limits.jerk)

    def interval_rows(self, model, scheme, start, mid, end, h, p):
        import casadi as ca

        return ca.vertcat(*[j * p for j in interval_jerks(scheme, start, mid, end, h)])

    def row_items(self, model, scheme):
        return np.tile(np.arange(model.n), jerk_values(scheme))


JERK = register_constraint(JerkLimit())

r"""The effort-rate limit ``|d tau_i/dt| <= R_i`` per joint (``limits.effort_rate``,
``limits.effort_rate_scale`` or the model's ``limits.effort_rate``).

The effort rate is the exact time derivative of the inverse dynamics along the motion
(:func:`planner.jerk.usage.effort_rate_expr`): at a collocation point of an interval it
takes that interval's jerk there (the derivative of its acceleration polynomial). The
collocation's rows are the effort rate over ``R`` at each collocation point of every
interval (both nodes, and the midpoint for Hermite–Simpson), each with the interval's
own jerk; between them the check between points measures it on the dense grid and
tightens where it is exceeded (``between = 'checked'``).
"""

from __future__ import annotations

import numpy as np

from planner.constraints.base import JointBound, bound_fraction, register_constraint
from planner.constraints.jerk import grid_jerk, interval_jerks, jerk_values


def effort_rate_of(model, q, qd, qdd, qddd):
    """d/dt rnea(q, qd, qdd) along a motion with jerk ``qddd`` (CasADi, (n, 1))."""
    import casadi as ca

    from planner.dynamics import rnea_expr
    from planner.jerk.usage import effort_rate_expr

    n = model.n
    x = [ca.SX.sym(name, n) for name in ("q", "qd", "qdd")]
    rnea = ca.Function("rnea", x, [rnea_expr(model, *x)])
    return effort_rate_expr(rnea, q, qd, qdd, qddd)


class EffortRateLimit(JointBound):
    name = "effort_rate"
    unit_word = "effort-rate limit"
    key = "limits.effort_rate"
    place = "interval"
    between = "checked"

    def usage(self, samples, ctx, grid=None):
        from planner.jerk.usage import effort_rate_batch  # CasADi, built once per robot

        rate = effort_rate_batch(ctx.robot, samples.q, samples.qd, samples.qdd, grid_jerk(grid))
        return bound_fraction(rate, ctx.limits.effort_rate)

    def interval_rows(self, model, scheme, start, mid, end, h, p):
        import casadi as ca

        jerks = interval_jerks(scheme, start, mid, end, h)
        if len(jerks) == 1:  # constant on the interval
            points = [(start, jerks[0]), (end, jerks[0])]
        else:  # linear: its middle value at the midpoint
            points = [(start, jerks[0]), (mid, 0.5 * (jerks[0] + jerks[1])), (end, jerks[1])]
        return ca.vertcat(*[effort_rate_of(model, *point, jerk) * p for point, jerk in points])

    def row_items(self, model, scheme):  # both ends, and the midpoint of a linear jerk
        return np.tile(np.arange(model.n), jerk_values(scheme) + 1)


EFFORT_RATE = register_constraint(EffortRateLimit())

r"""A :class:`~planner.retime.path.JointPath` and its s-derivatives as CasADi expressions.

The path is a C2 cubic spline, so it is exactly the first segment's cubic plus one
truncated cubic per interior knot (the truncated power basis):

.. math:: q(s) = p_0(s - s_0) + \sum_{k \ge 1} d_k \, (s - s_k)_+^3 ,

``d_k`` the step of the cubic coefficient at knot ``s_k``. ``q'``, ``q''`` and the
piecewise-constant ``q'''`` follow term by term, with no branch on the segment.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from planner.retime.path import JointPath


def path_derivatives_expr(path: JointPath, s: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """``(q, q', q'', q''')`` at the path parameter ``s`` (SX scalar), each (n, 1) SX.

    Raises:
        ValueError: the path's polynomial is not a C2 cubic spline.
    """
    c = np.asarray(path.poly.c, float)  # (degree+1, K-1, n), highest power first
    x = np.asarray(path.poly.x, float)
    if c.shape[0] > 4:
        raise ValueError(f"the path must be a cubic spline, got degree {c.shape[0] - 1}")
    c = np.concatenate([np.zeros((4 - c.shape[0],) + c.shape[1:]), c])
    a3, a2, a1, a0 = (ca.DM(c[m, 0]) for m in range(4))
    r = s - x[0]
    q = a0 + a1 * r + a2 * r**2 + a3 * r**3
    q1 = a1 + 2 * a2 * r + 3 * a3 * r**2
    q2 = 2 * a2 + 6 * a3 * r
    q3 = 6 * a3 + ca.DM.zeros(c.shape[2])
    for k in range(1, c.shape[1]):
        d = ca.DM(c[0, k] - c[0, k - 1])
        rk = ca.fmax(s - x[k], 0)
        q += d * rk**3
        q1 += 3 * d * rk**2
        q2 += 6 * d * rk
        q3 += 6 * d * ca.if_else(s > x[k], 1, 0)
    return q, q1, q2, q3


def path_derivatives_function(path: JointPath) -> ca.Function:
    """``s -> (q, qs, qss, qsss)`` as a casadi.Function (see :func:`path_derivatives_expr`)."""
    s = ca.SX.sym("s")
    return ca.Function("path", [s], list(path_derivatives_expr(path, s)), ["s"],
                       ["q", "qs", "qss", "qsss"])

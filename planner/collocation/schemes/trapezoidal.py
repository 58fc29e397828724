r"""Trapezoidal collocation.

The acceleration is linear between nodes, ``qdd(s) = a_0 + (a_1 - a_0) s / h``. The
velocity equation is the trapezoidal rule, exact for that acceleration,

.. math:: v_1 - v_0 = \tfrac{h}{2} (a_0 + a_1),

and the position equation is the trapezoidal rule with its end correction, the exact
double integral of the same acceleration,

.. math:: q_1 - q_0 = \tfrac{h}{2} (v_0 + v_1) - \tfrac{h^2}{12} (a_1 - a_0),

so that the interpolant (cubic q, quadratic qd, linear qdd, exact derivatives of one
another) satisfies both equations exactly. The scheme is second order. Integrals use the
trapezoidal rule.
"""

from __future__ import annotations

import numpy as np

from planner.collocation.schemes.base import Scheme


class Trapezoidal(Scheme):
    """Trapezoidal collocation (nodes only)."""

    name = "trapezoidal"
    midpoints = False

    def defects(self, q0, v0, a0, q1, v1, a1, h, mid=None):
        dq = q1 - q0 - h / 2 * (v0 + v1) + h**2 / 12 * (a1 - a0)
        dv = v1 - v0 - h / 2 * (a0 + a1)
        return [("q", dq), ("qd", dv)]

    def interior_bounds(self, v0, a0, v1, a1, am, h):
        # qd is quadratic: Bernstein coefficients v0, v0 + h a0 / 2, v1. qdd is linear,
        # bounded by its end values.
        return [("velocity", v0 + h * a0 / 2)]

    def velocity_bernstein(self, v0, a0, v1, a1, h):
        return [v0, v0 + h * a0 / 2, v1]

    def quadrature(self, f0, fm, f1, h):
        return h / 2 * (f0 + f1)

    def acceleration_coefficients(self, a0, am, a1, h: np.ndarray):
        return [a0, (a1 - a0) / h]

r"""Hermite–Simpson collocation, in separated form.

Each interval has a midpoint with its own positions ``q_m``, velocities ``v_m`` and
accelerations ``a_m`` (decision variables, so that the midpoint's inverse dynamics
depends on one point's variables only). The acceleration is the quadratic through
``a_0``, ``a_m``, ``a_1``; the velocity, its integral, is the cubic Hermite interpolant
of ``(v_0, a_0)`` and ``(v_1, a_1)``; the position, its integral, is a quartic. The
equations are Simpson's rule for both integrals (exact for these polynomials) and the
midpoint values of the interpolant:

.. math::
    v_m &= \tfrac{1}{2}(v_0 + v_1) + \tfrac{h}{8}(a_0 - a_1) \\
    q_m &= \tfrac{1}{2}(q_0 + q_1) + \tfrac{h}{8}(v_0 - v_1)
           + \tfrac{h^2}{96}(a_0 - 2 a_m + a_1) \\
    v_1 - v_0 &= \tfrac{h}{6}(a_0 + 4 a_m + a_1) \\
    q_1 - q_0 &= \tfrac{h}{6}(v_0 + 4 v_m + v_1)

The last term of ``q_m`` is the quartic's departure from the cubic Hermite midpoint
value: with it, the exported interpolant passes exactly through the midpoint state at
which the NLP constrained the effort. The scheme is fourth order in the states; integrals
use Simpson's rule.
"""

from __future__ import annotations

import numpy as np

from planner.collocation.schemes.base import Scheme


class HermiteSimpson(Scheme):
    """Hermite–Simpson collocation (nodes and interval midpoints)."""

    name = "hermite_simpson"
    midpoints = True

    def defects(self, q0, v0, a0, q1, v1, a1, h, mid=None):
        qm, vm, am = mid
        e_vm = vm - ((v0 + v1) / 2 + h / 8 * (a0 - a1))
        e_qm = qm - ((q0 + q1) / 2 + h / 8 * (v0 - v1) + h**2 / 96 * (a0 - 2 * am + a1))
        dv = v1 - v0 - h / 6 * (a0 + 4 * am + a1)
        dq = q1 - q0 - h / 6 * (v0 + 4 * vm + v1)
        return [("q_mid", e_qm), ("qd_mid", e_vm), ("q", dq), ("qd", dv)]

    def interior_bounds(self, v0, a0, v1, a1, am, h):
        # qd is the cubic Hermite of (v0, a0), (v1, a1): Bernstein coefficients v0,
        # v0 + h a0 / 3, v1 - h a1 / 3, v1. qdd is the quadratic through a0, am, a1:
        # middle coefficient 2 am - (a0 + a1) / 2; the effort, affine in qdd, is bounded
        # at the midpoint state with that acceleration.
        b = 2 * am - (a0 + a1) / 2
        return [("velocity", v0 + h * a0 / 3), ("velocity", v1 - h * a1 / 3),
                ("acceleration", b), ("midpoint_effort", b)]

    def velocity_bernstein(self, v0, a0, v1, a1, h):
        return [v0, v0 + h * a0 / 3, v1 - h * a1 / 3, v1]

    def quadrature(self, f0, fm, f1, h):
        return h / 6 * (f0 + 4 * fm + f1)

    def acceleration_coefficients(self, a0, am, a1, h: np.ndarray):
        c2 = 2 * (a0 - 2 * am + a1) / h**2
        c1 = (a1 - a0) / h - c2 * h
        return [a0, c1, c2]

r"""The interface every collocation scheme fills in.

A scheme says, for one mesh interval of length ``h`` between nodes 0 and 1, which
equations tie the nodes' positions ``q``, velocities ``v`` and accelerations ``a``
together (the *defects*, zero at a solution), how an integral over the interval is
approximated (its quadrature), and which piecewise polynomial interpolates the motion
between the nodes consistently with those equations. The same formulas serve CasADi
expressions (in the NLP) and numpy arrays (in the verification), since they are plain
arithmetic.

In both schemes the interpolant is the exact double integral of a piecewise polynomial
acceleration, so that the exported positions, velocities and accelerations are exact
derivatives of one another (what a controller replaying pos/vel/acc expects) and the
efforts at the collocation points are those the NLP constrained.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from planner.piecewise import Piecewise


class Scheme(ABC):
    """A collocation rule over one interval.

    Attributes:
        name: 'trapezoidal' or 'hermite_simpson'.
        midpoints: whether the scheme has a collocation point at each interval's middle
            (with its own q, v, a).
    """

    name: str
    midpoints: bool

    @abstractmethod
    def defects(self, q0, v0, a0, q1, v1, a1, h, mid=None) -> list[tuple[str, object]]:
        """Residuals of the scheme's equations over one interval.

        Args:
            q0, v0, a0, q1, v1, a1: positions, velocities, accelerations at the
                interval's nodes (arrays or CasADi columns of n entries).
            h: the interval's length [s].
            mid: (qm, vm, am) at the midpoint for schemes with midpoints.

        Returns:
            [(kind, residual)]: kind 'q' or 'qd' for an integral rule over the interval
            (a position [rad or m] or velocity [rad/s or m/s] residual), 'q_mid' or
            'qd_mid' for an identity defining the midpoint state.
        """

    @abstractmethod
    def interior_bounds(self, v0, a0, v1, a1, am, h) -> list[tuple[str, object]]:
        """Quantities whose bounds make the interpolant keep a limit over the whole
        interval: the inner Bernstein coefficients of the interval's polynomial velocity
        and acceleration. A polynomial on an interval lies within the range of its
        Bernstein coefficients, so bounding them (the end ones are the values at the
        points, bounded already) bounds it everywhere in between.

        Returns:
            [(kind, expression)] with kind 'velocity' or 'acceleration', or
            'midpoint_effort': an acceleration whose effort at the midpoint state is to be
            bounded (the effort is affine in the acceleration, so this bounds the effort
            of the interval's inner Bernstein coefficient with the state frozen at the
            midpoint).
        """

    @abstractmethod
    def velocity_bernstein(self, v0, a0, v1, a1, h) -> list:
        """The Bernstein coefficients of the interpolant's velocity over the interval,
        in order (the first is ``v0``, the last ``v1``): the velocity is the polynomial
        ``sum_k b_k B_k(s / h)`` of the degree-(K-1) Bernstein basis, K coefficients."""

    @abstractmethod
    def quadrature(self, f0, fm, f1, h):
        """The scheme's approximation of the integral over the interval of a function
        whose values at the nodes are f0, f1 (and fm at the midpoint)."""

    @abstractmethod
    def acceleration_coefficients(self, a0, am, a1, h: np.ndarray) -> list[np.ndarray]:
        """Polynomial coefficients of qdd(s) on s in [0, h], lowest power first, each
        of the shape of a0."""

    def position_coefficients(self, q0, v0, a0, am, a1, h) -> list:
        """Power-basis coefficients of q(s) on s in [0, h], lowest power first: the
        double integral of the acceleration polynomial from (q0, v0),
        ``q0 + v0 s + sum_j acc_j s^(j+2) / ((j+1)(j+2))``."""
        acc = self.acceleration_coefficients(a0, am, a1, h)
        return [q0, v0] + [c / ((j + 1) * (j + 2)) for j, c in enumerate(acc)]

    def acceleration_points(self, a0, am, a1) -> list:
        """The accelerations of one interval's collocation points in time order."""
        return [a0, am, a1] if self.midpoints else [a0, a1]

    def position_ppoly(self, t: np.ndarray, Q: np.ndarray, V: np.ndarray, A: np.ndarray,
                       Am: np.ndarray | None) -> Piecewise:
        """The positions as a piecewise polynomial: on each interval, the double
        integral of the scheme's acceleration polynomial from the interval's first node.

        Args:
            t: node times [s], shape (K+1,).
            Q, V, A: node positions, velocities, accelerations, shape (K+1, n).
            Am: midpoint accelerations, shape (K, n), for schemes with midpoints.

        Returns:
            A vector-valued piecewise polynomial of q over [t[0], t[-1]].
        """
        h = np.diff(t)[:, None]
        a_mid = Am if self.midpoints else None
        low_first = self.position_coefficients(Q[:-1], V[:-1], A[:-1], a_mid, A[1:], h)
        coeffs = np.stack(low_first[::-1])  # highest power first, (deg+1, K, n)
        return Piecewise(coeffs, t)

    def effort_ppoly(self, t: np.ndarray, tau_nodes: np.ndarray,
                     tau_mid: np.ndarray | None) -> Piecewise:
        """The efforts at the collocation points interpolated as the scheme interpolates
        its accelerations (linear between nodes; quadratic through node, midpoint and
        node): the torque a torque-controlled replay would apply."""
        h = np.diff(t)[:, None]
        c = self.acceleration_coefficients(tau_nodes[:-1], tau_mid, tau_nodes[1:], h)
        return Piecewise(np.stack(c[::-1]), t)


"""The trajectory value object: piecewise polynomials in time, sampled, checked, exported.

Every planner method returns a :class:`Trajectory`: joint positions, velocities and
accelerations as piecewise polynomials over the mesh (each method provides the
interpolant that agrees with its own equations), and efforts from the robot's inverse
dynamics of the interpolated motion. Its limits are checked by :mod:`planner.check`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.check import PER_INTERVAL, LimitUsage, check_trajectory, compute_limit_usage
from planner.limits import Limits
from planner.piecewise import Piecewise
from planner.robot import Robot
from planner.samples import Samples

if TYPE_CHECKING:
    from scipy.interpolate import PPoly


class Trajectory:
    """A joint trajectory over [0, duration].

    Args:
        robot: the robot whose inverse dynamics gives the efforts.
        q, qd, qdd: piecewise polynomials (:class:`~planner.piecewise.Piecewise` or
            scipy's PPoly, vector-valued of size n) over the same breakpoints; qd and
            qdd are those of the method's interpolant (the exact
            derivatives of q when the method's interpolant is consistent).
        scheme: a label of the interpolant ('hermite_simpson', 'trapezoidal', 'quintic').
        node_times: the times of the method's nodes (collocation knots, TOPPRA
            gridpoints), shape (K+1,); defaults to the breakpoints.
        ends: the exact positions at t = 0 and t = duration, each shape (n,) or None
            (a joint goal, say, is reached exactly: the polynomial evaluated at its end
            can miss it by a rounding, which at a joint limit leaves the range). Where
            given, :meth:`evaluate` returns them at those two times.
    """

    def __init__(
        self,
        robot: Robot,
        q: Piecewise | PPoly,
        qd: Piecewise | PPoly,
        qdd: Piecewise | PPoly,
        *,
        scheme: str,
        node_times: np.ndarray | None = None,
        ends: tuple[np.ndarray | None, np.ndarray | None] = (None, None),
    ) -> None:
        self.robot = robot
        self.q_poly, self.qd_poly, self.qdd_poly = q, qd, qdd
        self.scheme = scheme
        self.breaks = np.asarray(q.x, dtype=float)
        self.node_times = self.breaks if node_times is None else np.asarray(node_times, float)
        self.ends = tuple(None if e is None else np.asarray(e, float) for e in ends)

    # -- construction ------------------------------------------------------------------
    @classmethod
    def from_quintic(cls, robot: Robot, t, q, qd, qdd, *, scheme: str = "quintic",
                     node_times=None) -> Trajectory:
        """The C2 quintic Hermite through (q, qd, qdd) at knots ``t`` (shape (K+1,) and
        (K+1, n)); qd and qdd are the exact derivatives of q."""
        t = np.asarray(t, float)
        Q, QD, QDD = (np.asarray(x, float) for x in (q, qd, qdd))
        h = np.diff(t)[:, None]
        q0, v0, a0, q1, v1, a1 = Q[:-1], QD[:-1], QDD[:-1], Q[1:], QD[1:], QDD[1:]
        # q(s) = c0 + c1 s + ... + c5 s^5 on s in [0, h]
        c0, c1, c2 = q0, v0, a0 / 2
        dq = q1 - q0 - v0 * h - a0 * h**2 / 2
        dv = v1 - v0 - a0 * h
        da = a1 - a0
        c3 = (10 * dq - 4 * dv * h + da * h**2 / 2) / h**3
        c4 = (-15 * dq + 7 * dv * h - da * h**2) / h**4
        c5 = (6 * dq - 3 * dv * h + da * h**2 / 2) / h**5
        coeffs = np.stack([c5, c4, c3, c2, c1, c0])  # (6, K, n), highest power first
        pq = Piecewise(coeffs, t)
        return cls(robot, pq, pq.derivative(1), pq.derivative(2), scheme=scheme,
                   node_times=node_times)

    # -- evaluation --------------------------------------------------------------------
    @property
    def duration(self) -> float:
        return float(self.breaks[-1] - self.breaks[0])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.robot.joint_names

    @property
    def intervals(self) -> int:
        return len(self.node_times) - 1

    def evaluate(self, t) -> Samples:
        """The trajectory at times ``t`` [s] (clipped to [0, duration]), shape (N,)."""
        t = np.clip(np.atleast_1d(np.asarray(t, float)), self.breaks[0], self.breaks[-1])
        q, qd, qdd = self.q_poly(t), self.qd_poly(t), self.qdd_poly(t)
        for end, at in zip(self.ends, (self.breaks[0], self.breaks[-1]), strict=True):
            if end is not None:
                q[t == at] = end
        tau = self.robot.rnea_batch(q, qd, qdd)
        return Samples(t, q, qd, qdd, tau)

    def sample_uniform(self, rate: float) -> Samples:
        """Samples every 1/rate seconds from t = 0, and a last one at t = duration."""
        T = self.duration
        count = int(np.floor(T * rate * (1 + 1e-12) + 1e-9))
        t = np.arange(count + 1) / rate
        t = t[t < T - 1e-9]
        return self.evaluate(np.append(t, T))

    def dense_times(self, per_interval: int = 20) -> np.ndarray:
        """``per_interval`` evenly spaced samples in each node interval, ends included."""
        nodes = self.node_times
        s = np.linspace(0.0, 1.0, per_interval + 1)[:-1]
        t = (nodes[:-1, None] + np.diff(nodes)[:, None] * s[None, :]).ravel()
        return np.append(t, nodes[-1])

    def limit_usage(self, limits: Limits, per_interval: int = PER_INTERVAL) -> LimitUsage:
        """Worst usage of each joint limit on the check's dense grid
        (:mod:`planner.check`: ``per_interval + 1`` samples per interval, ends included)."""
        return check_trajectory(self, limits, per_interval=per_interval).limit_usage()

    def effort_integral(self, effort_limits, points_per_interval: int = 8) -> float:
        r"""``\int_0^T \sum_i (tau_i(t) / effort_i)^2 dt`` [s], the minimum-torque objective,
        by Gauss-Legendre quadrature on each node interval.

        Args:
            effort_limits: the effort bounds that normalise each joint, shape (n,).
            points_per_interval: Gauss-Legendre points per node interval.
        """
        x, w = np.polynomial.legendre.leggauss(points_per_interval)
        nodes = self.node_times
        h = np.diff(nodes)
        t = (nodes[:-1, None] + h[:, None] * (x[None, :] + 1) / 2).ravel()
        tau = self.evaluate(t).tau / np.asarray(effort_limits, float)
        integrand = np.sum(tau**2, axis=1).reshape(len(h), points_per_interval)
        return float(np.sum(integrand @ w * h / 2))

    def __repr__(self) -> str:
        return (f"Trajectory({self.robot.name!r}, duration={self.duration:.6g} s, "
                f"scheme={self.scheme!r}, intervals={self.intervals})")


__all__ = ["LimitUsage", "Samples", "Trajectory", "compute_limit_usage"]

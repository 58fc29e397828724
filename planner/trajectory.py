"""The trajectory value object: piecewise polynomials in time, sampled, checked, exported.

Every planner method returns a :class:`Trajectory`: joint positions, velocities and
accelerations as piecewise polynomials over the mesh (each method provides the
interpolant that agrees with its own equations), and efforts from the robot's inverse
dynamics of the interpolated motion.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.limits import KINDS, Limits
from planner.robot import Robot

if TYPE_CHECKING:  # scipy.interpolate is imported where a PPoly is made
    from scipy.interpolate import PPoly


@dataclass(frozen=True, eq=False)
class Samples:
    """A trajectory at given times.

    Attributes:
        t: times [s], shape (N,).
        q, qd, qdd: positions, velocities, accelerations, shape (N, n) [SI].
        tau: efforts rnea(q, qd, qdd), shape (N, n) [N m or N].
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray


@dataclass(frozen=True, eq=False)
class LimitUsage:
    """How close each joint comes to each limit, as a fraction of the limit.

    Position usage is ``max |q - mid| / half-range`` (1 at a bound); the others are
    ``max |x| / bound`` (0 where a joint has no bound). Values above 1 are violations.

    Attributes:
        usage: kind -> shape (n,) fraction, for kind in position, velocity,
            acceleration, effort.
        at_time: kind -> shape (n,) time [s] where each maximum occurs.
        samples_per_interval: density of the grid the check used.
    """

    usage: dict[str, np.ndarray]
    at_time: dict[str, np.ndarray]
    samples_per_interval: int

    @property
    def worst_per_joint(self) -> np.ndarray:
        """Largest usage over the kinds, per joint, shape (n,)."""
        return np.max(np.vstack([self.usage[k] for k in KINDS]), axis=0)

    @property
    def worst(self) -> float:
        return float(np.max(self.worst_per_joint))

    def worst_kind_per_joint(self) -> list[str]:
        stack = np.vstack([self.usage[k] for k in KINDS])
        return [KINDS[i] for i in np.argmax(stack, axis=0)]

    def as_dict(self, joint_names: tuple[str, ...]) -> dict:
        """JSON-ready {joint: {kind: usage, ..., 'worst': usage, 'worst_kind': kind}}."""
        kinds = self.worst_kind_per_joint()
        out = {}
        for j, name in enumerate(joint_names):
            entry = {k: float(self.usage[k][j]) for k in KINDS}
            entry["worst"] = float(self.worst_per_joint[j])
            entry["worst_kind"] = kinds[j]
            out[name] = entry
        return out


def usage_fractions(samples: Samples, limits: Limits) -> dict[str, np.ndarray]:
    """Each sample's usage of each limit, kind -> shape (N, n) fractions (see
    :class:`LimitUsage` for the definitions)."""
    mid = 0.5 * (limits.upper + limits.lower)
    half = 0.5 * (limits.upper - limits.lower)
    return {
        "position": np.abs(samples.q - mid) / half,
        "velocity": np.abs(samples.qd) / limits.velocity,
        "acceleration": np.where(
            np.isfinite(limits.acceleration), np.abs(samples.qdd) / limits.acceleration, 0.0
        ),
        "effort": np.abs(samples.tau) / limits.effort,
    }


def compute_limit_usage(samples: Samples, limits: Limits, samples_per_interval: int) -> LimitUsage:
    """Usage of every limit over the given samples."""
    values = usage_fractions(samples, limits)
    usage = {k: v.max(axis=0) for k, v in values.items()}
    at_time = {k: samples.t[np.argmax(v, axis=0)] for k, v in values.items()}
    return LimitUsage(usage, at_time, samples_per_interval)


class Trajectory:
    """A joint trajectory over [0, duration].

    Args:
        robot: the robot whose inverse dynamics gives the efforts.
        q, qd, qdd: piecewise polynomials (scipy PPoly, vector-valued of size n) over the
            same breakpoints; qd and qdd are those of the method's interpolant (the exact
            derivatives of q when the method's interpolant is consistent).
        scheme: a label of the interpolant ('hermite_simpson', 'trapezoidal', 'quintic').
        node_times: the times of the method's nodes (collocation knots, TOPPRA
            gridpoints), shape (K+1,); defaults to the breakpoints.
    """

    def __init__(
        self,
        robot: Robot,
        q: PPoly,
        qd: PPoly,
        qdd: PPoly,
        *,
        scheme: str,
        node_times: np.ndarray | None = None,
    ) -> None:
        self.robot = robot
        self.q_poly, self.qd_poly, self.qdd_poly = q, qd, qdd
        self.scheme = scheme
        self.breaks = np.asarray(q.x, dtype=float)
        self.node_times = self.breaks if node_times is None else np.asarray(node_times, float)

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
        from scipy.interpolate import PPoly

        pq = PPoly(coeffs, t)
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

    def limit_usage(self, limits: Limits, per_interval: int = 20) -> LimitUsage:
        """Worst usage of each limit on a dense grid (``per_interval`` per node interval)."""
        samples = self.evaluate(self.dense_times(per_interval))
        return compute_limit_usage(samples, limits, per_interval)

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

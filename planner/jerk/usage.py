r"""Jerk and effort-rate usage of a motion: how close it comes to the jerk bound ``J`` and
to the effort-rate bound ``R`` of each joint.

The effort rate is the exact time derivative of the inverse dynamics along the motion,

.. math:: \dot\tau = \frac{\partial\,\mathrm{rnea}}{\partial q}\,\dot q
        + \frac{\partial\,\mathrm{rnea}}{\partial \dot q}\,\ddot q
        + \frac{\partial\,\mathrm{rnea}}{\partial \ddot q}\,\dddot q ,

one forward-mode directional derivative of the robot's CasADi ``rnea``, Coulomb friction
included as the dynamics model it (``c tanh(qd / w)``, whose rate is
``c / w (1 - tanh²(qd / w)) qdd``: large where a joint reverses, which an effort-rate
limit then slows down).

Usage is ``max |x| / bound`` per joint, 0 where a joint has no bound (``inf``).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.interpolate import PPoly

from planner import caches
from planner.robot import Robot

# The model -> its effort-rate function (a model's rnea, and so its rate, is a function
# of the model's numbers alone: robots of equal models share one).
_RATE_FUNCTIONS = caches.cache("jerk.effort_rate", 16)


def effort_rate_expr(rnea: ca.Function, q, qd, qdd, qddd):
    """d/dt rnea(q, qd, qdd) along the motion [N m/s or N/s], (n, 1) (see the module
    docstring): ``jtimes`` of the rnea expression in the direction (qd, qdd, qddd), on
    fresh symbols, then applied to the arguments (symbols or expressions, SX or MX)."""
    n = rnea.size1_in(0)
    x = [ca.SX.sym(name, n) for name in ("q", "qd", "qdd", "qddd")]
    tau = rnea(x[0], x[1], x[2])
    rate = ca.jtimes(tau, ca.vertcat(x[0], x[1], x[2]), ca.vertcat(x[1], x[2], x[3]))
    return ca.Function("effort_rate", x, [rate])(q, qd, qdd, qddd)


def effort_rate_function(robot: Robot) -> ca.Function:
    """``effort_rate(q, qd, qdd, qddd) -> tau_dot`` [N m/s or N/s] as a casadi.Function,
    each (n, 1); built once per robot model (cache ``jerk.effort_rate``)."""
    return _RATE_FUNCTIONS.get_or_make(robot.model, lambda: _effort_rate_function(robot))


def _effort_rate_function(robot: Robot) -> ca.Function:
    n = robot.n
    q, qd, qdd, qddd = (ca.SX.sym(name, n) for name in ("q", "qd", "qdd", "qddd"))
    rate = effort_rate_expr(robot.functions.rnea, q, qd, qdd, qddd)
    return ca.Function("effort_rate", [q, qd, qdd, qddd], [rate],
                       ["q", "qd", "qdd", "qddd"], ["tau_dot"])


def effort_rate_batch(robot: Robot, q, qd, qdd, qddd) -> np.ndarray:
    """The effort rate over many states: inputs and output of shape (N, n)."""
    arrays = [np.atleast_2d(np.asarray(x, float)) for x in (q, qd, qdd, qddd)]
    if any(a.shape != arrays[0].shape or a.shape[1] != robot.n for a in arrays):
        raise ValueError(f"q, qd, qdd, qddd must all have shape (N, {robot.n})")
    return robot.evaluate_batch(effort_rate_function(robot), *arrays)[0]


@dataclass(frozen=True, eq=False)
class JerkSamples:
    """A motion with its jerk at given times.

    Attributes:
        t: times [s], shape (N,).
        q, qd, qdd, qddd: positions, velocities, accelerations, jerks, shape (N, n) [SI].
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    qddd: np.ndarray


@dataclass(frozen=True, eq=False)
class JerkUsage:
    """Jerk and effort-rate usage per joint.

    Attributes:
        usage: 'jerk' and 'effort_rate' -> shape (n,) fractions (above 1: violated).
        at_time: the same keys -> shape (n,) times [s] of each maximum.
        peak: the same keys -> shape (n,) largest magnitude [SI].
    """

    usage: dict[str, np.ndarray]
    at_time: dict[str, np.ndarray]
    peak: dict[str, np.ndarray]

    @property
    def worst(self) -> float:
        return float(max(np.max(v) for v in self.usage.values()))


def _fraction(x: np.ndarray, bound) -> np.ndarray:
    bound = np.broadcast_to(np.asarray(bound, float), x.shape[1:])
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isfinite(bound), np.abs(x) / bound, 0.0)


def jerk_usage(samples: JerkSamples, robot: Robot, jerk, effort_rate=None) -> JerkUsage:
    """Usage of the jerk bounds ``jerk`` and, with a robot and ``effort_rate`` bounds, of
    the effort-rate bounds, over the samples.

    Args:
        samples: the motion and its jerk.
        robot: the arm (its dynamics give the effort rate).
        jerk: |qddd| bounds [rad/s^3 or m/s^3], shape (n,) (inf: none).
        effort_rate: |d tau/dt| bounds [N m/s or N/s], shape (n,), or None (not checked).
    """
    values = {"jerk": samples.qddd}
    bounds = {"jerk": jerk}
    if effort_rate is not None:
        values["effort_rate"] = effort_rate_batch(robot, samples.q, samples.qd, samples.qdd,
                                                  samples.qddd)
        bounds["effort_rate"] = effort_rate
    usage, at_time, peak = {}, {}, {}
    for kind, x in values.items():
        frac = _fraction(x, bounds[kind])
        usage[kind] = frac.max(axis=0)
        at_time[kind] = samples.t[np.argmax(frac, axis=0)]
        peak[kind] = np.abs(x).max(axis=0)
    return JerkUsage(usage, at_time, peak)


def dense_jerk_samples(q: PPoly, per_interval: int = 20, qd: PPoly | None = None,
                       qdd: PPoly | None = None) -> JerkSamples:
    """``per_interval + 1`` samples on each piece of ``q`` (a vector-valued PPoly of
    degree >= 3), both ends included, each end evaluated on its own piece (the jerk steps
    at breakpoints: both one-sided values are sampled). ``qd`` and ``qdd`` default to the
    derivatives of ``q``; the jerk is that of ``qdd`` (exact)."""
    qd = q.derivative(1) if qd is None else qd
    qdd = q.derivative(2) if qdd is None else qdd
    qddd = qdd.derivative(1)
    frac = np.linspace(0.0, 1.0, per_interval + 1)
    tau = np.diff(q.x)[:, None] * frac[None, :]  # (P, M)

    def pieces(poly: PPoly) -> np.ndarray:
        c = poly.c.transpose(1, 0, 2)  # (P, k+1, n), highest power first
        powers = tau[..., None] ** np.arange(c.shape[1] - 1, -1, -1)
        return np.matmul(powers, c).reshape(-1, c.shape[2])

    t = (q.x[:-1, None] + tau).ravel()
    return JerkSamples(t, *(pieces(p) for p in (q, qd, qdd, qddd)))


def trajectory_jerk_usage(traj, jerk, effort_rate=None, per_interval: int = 20) -> JerkUsage:
    """:func:`jerk_usage` of a :class:`planner.trajectory.Trajectory` on the dense grid of
    :func:`dense_jerk_samples` over its pieces (the jerk is the exact derivative of its
    acceleration polynomials)."""
    samples = dense_jerk_samples(traj.q_poly, per_interval, traj.qd_poly, traj.qdd_poly)
    return jerk_usage(samples, traj.robot, jerk, effort_rate)


def sample_rates(traj, limits, samples) -> dict[str, np.ndarray]:
    """The jerk (exact derivative of the acceleration polynomials) and, when ``limits``
    has an effort-rate limit, the effort rate at the times of ``samples`` (a
    :class:`~planner.samples.Samples` of ``traj``): {'jerk': (N, n)[, 'effort_rate':
    (N, n)]} [rad/s^3 or m/s^3, N m/s or N/s]."""
    jerk = np.asarray(traj.qdd_poly.derivative()(samples.t), float).reshape(samples.q.shape)
    out = {"jerk": jerk}
    if getattr(limits, "effort_rate", None) is not None:
        out["effort_rate"] = effort_rate_batch(traj.robot, samples.q, samples.qd, samples.qdd,
                                               jerk)
    return out


__all__ = ["JerkSamples", "JerkUsage", "dense_jerk_samples", "effort_rate_batch",
           "effort_rate_expr", "effort_rate_function", "jerk_usage", "sample_rates",
           "trajectory_jerk_usage"]

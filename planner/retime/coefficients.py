r"""The limits along a path as TOPPRA's linear constraints in ``(u, x) = (sdd, sd^2)``.

On a path ``q(s)`` moving at ``sd = ds/dt > 0``: ``qd = q' sd`` and
``qdd = q' sdd + q'' sd^2``, so the project's inverse dynamics gives

.. math:: \tau = a(s)\,\ddot s + b(s)\,\dot s^2 + c(s) + V q'(s)\,\dot s
          + F_c\,\mathrm{sign}(q'(s)),

with ``a = M(q) q'`` (armature included), ``b = M(q) q'' + C(q, q') q'`` and
``c = g(q)``, all three from :func:`planner.dynamics.rnea_expr` in one casadi.Function
mapped over every gridpoint; ``V`` and ``F_c`` are the model's viscous and Coulomb
friction. Friction enters conservatively:

- Coulomb: the upper effort row takes the largest and the lower row the smallest
  ``sign(q_j')`` over the two intervals next to the gridpoint (so a sign change between
  gridpoints counts both ways), and both signs at the two ends, where the arm may be at
  rest and ``qd`` is zero only up to round-off;
- viscous, ``w sd = w sqrt(x)`` with ``w = V q'``: an upper bound by the tangent of
  ``sqrt`` at a linearisation point ``x0`` (valid for every x) and a lower bound by the
  chord from 0 to the velocity bound ``x_max`` (valid below it), re-linearised by the
  caller at the previous solution.

Rows, each ``a_k u + b_k x + c_k <= g_k``: effort upper (n), effort lower (n),
acceleration upper and lower (for joints with a bound); the velocity limit is the bound
``x <= x_max = min_j (v_j / |q_j'|)^2``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
from toppra.constraint import DiscretizationType, LinearConstraint
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from planner import caches
from planner.dynamics import rnea_expr
from planner.limits import Limits
from planner.model import RobotModel
from planner.retime.path import JointPath, joint_extrema
from planner.robot import Robot

X_CAP = 1e16  # bound of x where no joint moves (toppra's own cap on sd is 1e8)

# The model -> its path_torque_function (a function of the model's numbers alone: robots
# of equal models share one, and the cache keeps no robot alive).
_PATH_TORQUE = caches.cache("retime.path_torque", 16)


def path_torque_function(robot: Robot) -> ca.Function:
    """``(q, q', q'') -> (a, b, c)``, each (n,): the coefficients of the effort along a
    path (units in :class:`PathCoefficients`), without friction (built once per model)."""
    return _PATH_TORQUE.get_or_make(robot.model, lambda: _path_torque_function(robot.model))


def _path_torque_function(model: RobotModel) -> ca.Function:
    n = model.n
    q, qs, qss = (ca.SX.sym(name, n) for name in ("q", "qs", "qss"))
    zero = ca.SX.zeros(n)
    a = rnea_expr(model, q, zero, qs, gravity=False, friction=False)
    b = rnea_expr(model, q, qs, qss, gravity=False, friction=False)
    c = rnea_expr(model, q, zero, zero, friction=False)
    return ca.Function("path_torque", [q, qs, qss], [a, b, c], ["q", "qs", "qss"],
                       ["a", "b", "c"])


@dataclass(frozen=True, eq=False)
class PathCoefficients:
    """The path and dynamics at the gridpoints, each array shape (N+1, n) unless noted.

    Attributes:
        s: gridpoints, shape (N+1,).
        q, qs, qss: q(s), q'(s), q''(s) [rad or m per unit s].
        a, b, c: effort coefficients without friction [N m or N per unit].
        coulomb_hi, coulomb_lo: Coulomb terms of the upper and lower effort rows.
        viscous: w = V q'(s): the viscous effort is w * sd.
    """

    s: np.ndarray
    q: np.ndarray
    qs: np.ndarray
    qss: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    coulomb_hi: np.ndarray
    coulomb_lo: np.ndarray
    viscous: np.ndarray


def compute_coefficients(robot: Robot, path: JointPath, s: np.ndarray) -> PathCoefficients:
    """Evaluate path, effort coefficients and friction terms at the gridpoints ``s``."""
    q, qs, qss = path(s), path(s, 1), path(s, 2)
    a, b, c = robot.evaluate_batch(path_torque_function(robot), q, qs, qss)
    joints = robot.model.joints
    fc = np.array([j.coulomb for j in joints])
    fv = np.array([j.viscous for j in joints])
    hi = lo = np.zeros_like(q)
    if np.any(fc > 0):
        hi, lo = _sign_range(path, s, qs)
    return PathCoefficients(s, q, qs, qss, a, b, c, fc * hi, fc * lo, fv * qs)


def _sign_range(path: JointPath, s: np.ndarray, qs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Largest and smallest sign(q_j') over [s_{i-1}, s_{i+1}], each (N+1, n)."""
    sg = np.sign(qs)
    prev = np.vstack([sg[:1], sg[:-1]])
    nxt = np.vstack([sg[1:], sg[-1:]])
    hi = np.maximum(np.maximum(prev, sg), nxt)
    lo = np.minimum(np.minimum(prev, sg), nxt)
    lo_win = np.concatenate([[s[0]], s[:-1]])
    hi_win = np.concatenate([s[1:], [s[-1]]])
    for j in range(qs.shape[1]):
        for r in joint_extrema(path, j):
            inside = (lo_win <= r) & (r <= hi_win)
            hi[inside, j], lo[inside, j] = 1.0, -1.0
    # at an end at rest qd is 0 up to the round-off of the exported polynomial, where
    # sign(qd) may take any value: count on no direction there
    for i in (0, -1):
        moving = qs[i] != 0
        hi[i, moving], lo[i, moving] = 1.0, -1.0
    return hi, lo


@dataclass(frozen=True, eq=False)
class Rows:
    """TOPPRA's constraint rows ``a u + b x + c <= g`` at every gridpoint.

    Attributes:
        a, b, c: shape (N+1, m); g: shape (m,).
        x_max: the velocity bound of x per gridpoint, shape (N+1,).
        labels: (joint index, kind, side) of each row, kind 'effort' or 'acceleration',
            side +1 (upper) or -1 (lower).
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    g: np.ndarray
    x_max: np.ndarray
    labels: list[tuple[int, str, int]]


def velocity_bound(qs: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """``min_j (v_j / |q_j'|)^2`` per gridpoint, shape (N+1,), capped at X_CAP."""
    with np.errstate(divide="ignore"):
        x = np.min((velocity / np.abs(qs)) ** 2, axis=1)
    return np.minimum(x, X_CAP)


def build_rows(coef: PathCoefficients, limits: Limits, x_lin: np.ndarray | None) -> Rows:
    """The rows for ``limits`` (the limits of this solve, margins included).

    Args:
        coef: the path coefficients.
        limits: velocity, acceleration and effort bounds to enforce.
        x_lin: linearisation points of the viscous term, shape (N+1,), or None for the
            velocity bound.
    """
    n = coef.q.shape[1]
    x_max = velocity_bound(coef.qs, limits.velocity)
    w = coef.viscous
    b_hi = b_lo = c_hi = c_lo = np.zeros_like(w)
    if np.any(w != 0):
        x0 = x_max if x_lin is None else np.clip(x_lin, 1e-6 * x_max, x_max)
        root0 = np.sqrt(x0)[:, None]
        chord = w / np.sqrt(x_max)[:, None]
        tan_slope, tan_const = w / (2 * root0), w * root0 / 2
        pos = w >= 0
        b_hi, c_hi = np.where(pos, tan_slope, chord), np.where(pos, tan_const, 0.0)
        b_lo, c_lo = np.where(pos, chord, tan_slope), np.where(pos, 0.0, tan_const)
    a_rows = [coef.a, -coef.a]
    b_rows = [coef.b + b_hi, -(coef.b + b_lo)]
    c_rows = [coef.c + coef.coulomb_hi + c_hi, -(coef.c + coef.coulomb_lo + c_lo)]
    g = [limits.effort, limits.effort]
    labels = [(j, "effort", 1) for j in range(n)] + [(j, "effort", -1) for j in range(n)]
    acc = np.flatnonzero(np.isfinite(limits.acceleration))
    if acc.size:
        a_rows += [coef.qs[:, acc], -coef.qs[:, acc]]
        b_rows += [coef.qss[:, acc], -coef.qss[:, acc]]
        c_rows += [np.zeros((len(coef.s), acc.size))] * 2
        g += [limits.acceleration[acc]] * 2
        labels += [(int(j), "acceleration", 1) for j in acc]
        labels += [(int(j), "acceleration", -1) for j in acc]
    return Rows(np.hstack(a_rows), np.hstack(b_rows), np.hstack(c_rows), np.concatenate(g),
                x_max, labels)


class RowsConstraint(LinearConstraint):
    """The rows as one toppra constraint, interpolation discretisation (each stage's
    ``u`` also satisfies the next gridpoint's rows at ``x + 2 ds u``)."""

    def __init__(self, rows: Rows) -> None:
        super().__init__()
        self.rows = rows
        self.dof = rows.a.shape[1]
        self.identical = True
        self.set_discretization_type(DiscretizationType.Interpolation)
        self._format_string = f"    {len(rows.g)} effort and acceleration rows\n"

    def compute_constraint_params(self, path, gridpoints):
        r = self.rows
        a, b, c, F, g, _, _ = canlinear_colloc_to_interpolate(
            r.a, r.b, r.c, np.eye(len(r.g)), r.g, None, None, gridpoints, identical=True)
        xbound = np.column_stack([np.zeros_like(r.x_max), r.x_max])
        return a, b, c, F, g, None, xbound

r"""TOPPRA's velocity profile on the gridpoints, and the exact trajectory it defines.

Between gridpoints ``s_i`` and ``s_{i+1}`` TOPPRA holds the path acceleration
``u_i = sdd`` constant, so ``x = sd^2`` is linear in s and, with ``tau = t - t_i``,

.. math:: s(t) = s_i + \dot s_i \tau + u_i \tau^2 / 2, \qquad
          t_{i+1} - t_i = 2 (s_{i+1} - s_i) / (\dot s_i + \dot s_{i+1}).

The gridpoints contain every spline knot, so on each interval the path is one cubic and
``q(t) = q(s(t))`` is a polynomial of degree 6 in ``tau``: :func:`compose_trajectory`
builds it exactly (no fitting), and ``qd``, ``qdd`` are its exact derivatives.
``u_i`` is recomputed from the gridpoint speeds, ``(x_{i+1} - x_i) / (2 (s_{i+1} - s_i))``,
so that the pieces meet in position and velocity.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from math import factorial

import numpy as np
import toppra.algorithm
from scipy.interpolate import PPoly
from toppra.exceptions import ToppraError
from toppra.interpolator import AbstractGeometricPath

from planner.retime.coefficients import Rows, RowsConstraint
from planner.retime.path import JointPath
from planner.robot import Robot
from planner.trajectory import Trajectory


class ToppraPath(AbstractGeometricPath):
    """A :class:`JointPath` in toppra's path interface (s in [0, 1])."""

    def __init__(self, path: JointPath) -> None:
        self.path = path

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        out = self.path(path_positions, order)
        return out[0] if np.isscalar(path_positions) else out

    @property
    def dof(self) -> int:
        return self.path.n

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, 1.0])

    @property
    def waypoints(self):
        return self.path.knots, self.path.waypoints


@dataclass(frozen=True, eq=False)
class Profile:
    """TOPPRA's outcome on one set of rows.

    Attributes:
        ok: a profile was found.
        x: squared path speed at the gridpoints, shape (N+1,) (NaN where not found).
        controllable: the controllable sets of x, shape (N+1, 2) (NaN where empty),
            or None when not computed.
        code: toppra's return code name.
    """

    ok: bool
    x: np.ndarray
    controllable: np.ndarray | None
    code: str


def run_toppra(path: JointPath, s: np.ndarray, rows: Rows, sd_start: float,
               sd_end: float) -> Profile:
    """Time-optimal squared path speeds on the gridpoints ``s`` under ``rows``, from
    path speed ``sd_start`` to ``sd_end`` [1/s]."""
    logger = logging.getLogger("toppra")
    level = logger.level
    logger.setLevel(logging.ERROR)  # its warnings on failure are reported as our errors
    try:
        instance = toppra.algorithm.TOPPRA([RowsConstraint(rows)], ToppraPath(path),
                                           gridpoints=s, solver_wrapper="seidel")
        _, sd, _, K = instance.compute_parameterization(sd_start, sd_end, return_data=True)
    except (ValueError, ArithmeticError, ToppraError) as exc:
        return Profile(False, np.full(len(s), np.nan), None, f"error: {exc}")
    finally:
        logger.setLevel(level)
    code = instance.problem_data.return_code.name
    if sd is None or np.any(np.isnan(sd)):
        return Profile(False, np.full(len(s), np.nan), K, code)
    return Profile(True, np.asarray(sd, float) ** 2, K, code)


def node_times(s: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Times of the gridpoints [s], shape (N+1,); inf when two successive speeds are 0."""
    sd = np.sqrt(np.maximum(x, 0.0))
    with np.errstate(divide="ignore"):
        dt = 2.0 * np.diff(s) / (sd[:-1] + sd[1:])
    return np.concatenate([[0.0], np.cumsum(dt)])


def _polymul(p: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Row-wise product of polynomials, ascending coefficients: (N, a) x (N, b)."""
    out = np.zeros((p.shape[0], p.shape[1] + r.shape[1] - 1))
    for k in range(r.shape[1]):
        out[:, k:k + p.shape[1]] += p * r[:, k:k + 1]
    return out


def compose_pieces(path: JointPath, s: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, PPoly]:
    """``q(t) = q(s(t))`` as a piecewise polynomial in t.

    Returns:
        (t, poly): gridpoint times, shape (N+1,), and the PPoly of degree 2 * (path
        degree), vector-valued of size n, with breakpoints t.
    """
    t = node_times(s, x)
    sd = np.sqrt(np.maximum(x, 0.0))
    u = np.diff(np.maximum(x, 0.0)) / (2.0 * np.diff(s))
    r = np.column_stack([np.zeros_like(u), sd[:-1], u / 2])  # s(t) - s_i, ascending in tau
    degree = path.poly.c.shape[0] - 1
    left = s[:-1]
    power = np.ones((len(u), 1))
    coeffs = np.zeros((len(u), 2 * degree + 1, path.n))
    for k in range(degree + 1):
        taylor = path(left, k) / factorial(k)  # (N, n): exact Taylor terms of the cubic piece
        coeffs[:, : power.shape[1], :] += power[:, :, None] * taylor[:, None, :]
        power = _polymul(power, r)
    c = coeffs[:, ::-1, :].transpose(1, 0, 2)  # (deg+1, N, n), highest power first
    return t, PPoly(c, t, extrapolate=True)


def compose_trajectory(robot: Robot, path: JointPath, s: np.ndarray, x: np.ndarray) -> Trajectory:
    """The retimed trajectory (scheme 'toppra'), node times at the gridpoints; it starts
    and ends exactly at the path's first and last waypoints (``Trajectory.ends``)."""
    t, pq = compose_pieces(path, s, x)
    return Trajectory(robot, pq, pq.derivative(1), pq.derivative(2), scheme="toppra",
                      node_times=t, ends=(path.waypoints[0], path.waypoints[-1]))

"""The dense grid of the check between points.

On every interval between the trajectory's breakpoints (the collocation nodes, the
TOPPRA gridpoints) the grid has ``per_interval + 1`` evenly spaced samples, both ends
included; each interval is evaluated with its own polynomial, so an interval's right end
is its own left limit (which matters where the acceleration jumps at a node). With an
even ``per_interval`` the interval midpoints are samples too. The first and last
positions are the trajectory's exact ``ends`` where it has them, as
:meth:`Trajectory.evaluate` gives them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.samples import Samples

if TYPE_CHECKING:  # annotations only: the check sits below the trajectory
    from planner.trajectory import Trajectory


@dataclass(frozen=True, eq=False)
class DenseGrid:
    """A trajectory sampled for the check.

    Attributes:
        trajectory: the trajectory sampled.
        per_interval: samples per interval beyond the first (per_interval + 1 in all).
        samples: the samples, interval after interval, shape (N (per_interval + 1), n).
    """

    trajectory: Trajectory
    per_interval: int
    samples: Samples

    @property
    def intervals(self) -> int:
        return len(self.trajectory.breaks) - 1

    def window(self, values: np.ndarray) -> np.ndarray:
        """Per-sample values (N (per + 1), k) reshaped to (N, per + 1, k)."""
        return values.reshape(self.intervals, self.per_interval + 1, -1)

    def evaluate(self, poly) -> np.ndarray:
        """Any piecewise polynomial on the trajectory's breakpoints (a scipy PPoly,
        vector-valued) at the grid's samples, each interval by its own piece: shape
        (N (per + 1), k). Kinds use it for derivatives the samples do not hold (jerk:
        ``grid.evaluate(traj.qdd_poly.derivative())``)."""
        return _pieces(poly, _powers(self.trajectory.breaks, self.per_interval,
                                     poly.c.shape[0] - 1))


def _powers(breaks: np.ndarray, per_interval: int, degree: int) -> np.ndarray:
    """(N, per + 1, degree + 1): each sample's offset in its interval to the powers
    degree, ..., 1, 0."""
    frac = np.linspace(0.0, 1.0, per_interval + 1)
    tau = np.diff(breaks)[:, None] * frac[None, :]
    return tau[..., None] ** np.arange(degree, -1, -1)


def _pieces(poly, powers: np.ndarray) -> np.ndarray:
    """``poly`` at the samples of ``powers`` (of at least its degree)."""
    c = poly.c.transpose(1, 0, 2)  # (N, k+1, n), highest power first
    return np.matmul(powers[..., powers.shape[2] - c.shape[1]:], c).reshape(-1, c.shape[2])


def dense_grid(traj: Trajectory, per_interval: int) -> DenseGrid:
    """The dense grid of ``traj`` with ``per_interval + 1`` samples per interval."""
    powers = _powers(traj.breaks, per_interval, traj.q_poly.c.shape[0] - 1)
    q, qd, qdd = (_pieces(p, powers) for p in (traj.q_poly, traj.qd_poly, traj.qdd_poly))
    first, last = traj.ends  # exact start and goal positions where the trajectory has them
    if first is not None:
        q[0] = first
    if last is not None:
        q[-1] = last
    frac = np.linspace(0.0, 1.0, per_interval + 1)
    t = (traj.breaks[:-1, None] + np.diff(traj.breaks)[:, None] * frac[None, :]).ravel()
    samples = Samples(t, q, qd, qdd, traj.robot.rnea_batch(q, qd, qdd))
    return DenseGrid(traj, per_interval, samples)

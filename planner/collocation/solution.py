"""A solved NLP read back in physical units, and its trajectory.

The trajectory's positions are the scheme's own interpolant
(:meth:`~planner.collocation.schemes.Scheme.position_ppoly`); its velocities and
accelerations are the exact derivatives of the positions, so that exported
pos/vel/acc are consistent, and the efforts are the inverse dynamics of that motion,
equal at every collocation point to the efforts the NLP constrained.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.collocation.guess import mesh_times
from planner.collocation.nlp.scaling import Scales
from planner.collocation.nlp.structure import Layout
from planner.collocation.schemes import Scheme
from planner.problem import JointTarget, Problem
from planner.robot import Robot
from planner.trajectory import Trajectory


@dataclass(frozen=True, eq=False)
class Solution:
    """The collocation points of a solution.

    Attributes:
        durations: phase durations (P,) [s].
        t: node times (N+1,) [s]; t_mid: midpoint times (N,) [s].
        q, qd, qdd: node values (N+1, n).
        q_mid, qd_mid, qdd_mid: midpoint values (N, n) (empty without midpoints).
    """

    durations: np.ndarray
    t: np.ndarray
    t_mid: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    q_mid: np.ndarray
    qd_mid: np.ndarray
    qdd_mid: np.ndarray

    @property
    def duration(self) -> float:
        return float(self.durations.sum())


def unpack(x: np.ndarray, layout: Layout, scales: Scales, fractions: np.ndarray) -> Solution:
    """Read the scaled decision vector ``x`` (nx,) into physical units."""
    n = layout.n
    durations = x[layout.t].copy()
    t, t_mid = mesh_times(layout, fractions, durations)

    def split(index: np.ndarray):
        z = x[index] * scales.point
        return z[:, :n], z[:, n:2 * n], z[:, 2 * n:]

    node = split(layout.node)
    if layout.midpoints:
        mid = split(layout.mid)
    else:
        mid = (np.zeros((0, n)),) * 3
        t_mid = np.zeros(0)
    return Solution(durations, t, t_mid, *node, *mid)


def to_trajectory(robot: Robot, scheme: Scheme, sol: Solution,
                  problem: Problem | None = None) -> Trajectory:
    """The scheme's interpolant of ``sol`` as a Trajectory.

    With ``problem``, the trajectory's first position is the start's and its last the
    goal's where the goal is a joint target, exactly: the NLP fixes those nodes, but the
    unscaled node and the polynomial evaluated at the end of its last interval can each
    miss the fixed value by a rounding, and a start or goal at a joint limit would then
    leave the range in the exported rows by an ulp.
    """
    qp = scheme.position_ppoly(sol.t, sol.q, sol.qd, sol.qdd,
                               sol.qdd_mid if scheme.midpoints else None)
    ends = (None, None)
    if problem is not None:
        goal = problem.goal.positions if isinstance(problem.goal, JointTarget) else None
        ends = (problem.start.positions, goal)
    return Trajectory(robot, qp, qp.derivative(1), qp.derivative(2), scheme=scheme.name,
                      node_times=sol.t, ends=ends)


def pack(layout: Layout, scales: Scales, sol: Solution) -> np.ndarray:
    """The inverse of :func:`unpack`: a scaled decision vector (nx,)."""
    x = np.zeros(layout.nx)
    x[layout.t_interval] = sol.durations[layout.phase_of]
    x[layout.node] = np.hstack([sol.q, sol.qd, sol.qdd]) / scales.point
    if layout.midpoints:
        x[layout.mid] = np.hstack([sol.q_mid, sol.qd_mid, sol.qdd_mid]) / scales.point
    return x

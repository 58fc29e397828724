"""Checks a solution carries: collocation defects and local integration error.

- Defects: the residuals of the scheme's equations evaluated at the solution's points
  (zero up to the solver's tolerance).
- Local integration error: from each node, the forward dynamics ``qdd = M^-1 (tau - h)``
  is integrated over one interval with a high-accuracy integrator (extrapolation of the
  modified midpoint rule, :func:`planner.ode.integrate`, relative and absolute
  tolerances 1e-11 in every component) under the planned effort, and the state reached
  is compared with the next node. The planned effort between collocation points is the
  one a torque-controlled replay would apply: the efforts at the collocation points,
  interpolated as the scheme interpolates accelerations (linear between nodes for the
  trapezoidal scheme, quadratic through node, midpoint and node for Hermite–Simpson).
  The error measures how well the planned efforts reproduce the planned motion, and falls
  as the mesh is refined. (Integrating the efforts of the interpolated motion itself would
  reproduce the interpolant exactly and measure nothing.)
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from planner.collocation.schemes import Scheme
from planner.collocation.solution import Solution
from planner.ode import integrate
from planner.robot import Robot

RTOL = ATOL = 1e-11
MAX_EVALUATIONS = 200000  # of the dynamics over the whole motion (all intervals at once)
MAX_WALL = 60.0  # wall-clock limit of the integration [s]


class _Stop(Exception):
    """The integration ran past its evaluation or wall-clock limit."""


def defects(scheme: Scheme, sol: Solution) -> dict[str, float]:
    """Largest residual of the position equations [rad or m] and of the velocity
    equations [rad/s or m/s]."""
    h = np.diff(sol.t)[:, None]
    mid = (sol.q_mid, sol.qd_mid, sol.qdd_mid) if scheme.midpoints else None
    res = scheme.defects(sol.q[:-1], sol.qd[:-1], sol.qdd[:-1], sol.q[1:], sol.qd[1:],
                         sol.qdd[1:], h, mid)
    out = {"q": 0.0, "qd": 0.0}
    for kind, r in res:
        key = kind.removesuffix("_mid")
        out[key] = max(out[key], float(np.max(np.abs(r), initial=0.0)))
    return out


def point_efforts(robot: Robot, sol: Solution) -> tuple[np.ndarray, np.ndarray | None]:
    """Efforts at the nodes (N+1, n) and midpoints (N, n), or None without midpoints."""
    tau = robot.rnea_batch(sol.q, sol.qd, sol.qdd)
    tau_mid = robot.rnea_batch(sol.q_mid, sol.qd_mid, sol.qdd_mid) if len(sol.t_mid) else None
    return tau, tau_mid


def integration_error(robot: Robot, scheme: Scheme, sol: Solution, *,
                      max_evaluations: int = MAX_EVALUATIONS, max_wall: float = MAX_WALL
                      ) -> dict[str, Any]:
    """Largest local integration error over the intervals: position [rad or m] and
    velocity [rad/s or m/s], and the same relative to the largest |q| step and |qd|.

    The integrator stops, as a failure (``success`` False, ``reason`` says why, the
    errors infinite), after ``max_evaluations`` evaluations of the dynamics (each of all
    the intervals at once) or ``max_wall`` seconds: it never hangs.

    Returns:
        {'position', 'velocity', 'relative': float; 'per_interval': (N,) relative error
        of each interval, the larger of 'per_interval_position' (its largest position
        error over the largest |q| step of the whole motion) and 'per_interval_velocity'
        (its largest velocity error over the largest |qd|), each (N,); 'success': bool;
        'reason': str ('' on success)}.
    """
    tau, tau_mid = point_efforts(robot, sol)
    effort = scheme.effort_ppoly(sol.t, tau, tau_mid)
    N, n = len(sol.t) - 1, robot.n
    t0, h = sol.t[:-1], np.diff(sol.t)
    fd = robot.functions.forward_dynamics.map(N)
    evals = [0]
    started = time.perf_counter()

    def rhs(s, y):
        evals[0] += 1
        if evals[0] > max_evaluations:
            raise _Stop("the integration check stopped at its limit of "
                        f"{max_evaluations} evaluations of the dynamics")
        if time.perf_counter() - started > max_wall:
            raise _Stop(f"the integration check stopped at its time limit of {max_wall:g} s")
        Y = y.reshape(2, N, n)
        t = t0 + s * h
        tq = effort(t)
        acc = np.array(fd(Y[0].T, Y[1].T, tq.T)).T
        return np.concatenate([(Y[1] * h[:, None]).ravel(), (acc * h[:, None]).ravel()])

    y0 = np.concatenate([sol.q[:-1].ravel(), sol.qd[:-1].ravel()])
    try:
        out = integrate(rhs, (0.0, 1.0), y0, rtol=RTOL, atol=ATOL)
        reason = "" if out.success else f"the integration check failed: {out.message}"
    except _Stop as stop:
        out, reason = None, str(stop)
    if out is None or not out.success or not np.all(np.isfinite(out.y)):
        reason = reason or "the integration check met a NaN or infinite state"
        return {"position": np.inf, "velocity": np.inf, "relative": np.inf,
                "per_interval": np.full(N, np.inf), "per_interval_position": np.full(N, np.inf),
                "per_interval_velocity": np.full(N, np.inf), "success": False,
                "reason": reason}
    end = out.y.reshape(2, N, n)
    err_q = np.abs(end[0] - sol.q[1:])
    err_v = np.abs(end[1] - sol.qd[1:])
    dq = max(float(np.max(np.abs(np.diff(sol.q, axis=0)))), 1e-12)
    vmax = max(float(np.max(np.abs(sol.qd))), 1e-12)
    per_q, per_v = err_q.max(axis=1) / dq, err_v.max(axis=1) / vmax
    per = np.maximum(per_q, per_v)
    return {
        "position": float(err_q.max()),
        "velocity": float(err_v.max()),
        "relative": float(per.max()),
        "per_interval": per,
        "per_interval_position": per_q,
        "per_interval_velocity": per_v,
        "success": True,
        "reason": "",
    }

"""A plain Hermite–Simpson transcription of the reference problem, for comparison.

What a first transcription looks like: the whole NLP written out in CasADi SX (compressed
Hermite–Simpson: the midpoint state from the Hermite formulas, the midpoint
acceleration a variable), one duration variable, variables scaled by the limits, exact
Hessian by CasADi (``expand``), IPOPT's default barrier strategy, a cubic rest-to-rest
guess lasting 1 s. No structure reuse, compiled code, objective scaling or checks
between points. ``bench_ocp.py`` uses it with the check of its interpolant
(``check=True``); ``bench_latency.py`` as the lean script a user would write (import,
build, one IPOPT solve: ``check=False``, which imports nothing of the planner but what
the caller passes in).
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

if TYPE_CHECKING:
    from planner.robot import Robot


def plain_hermite_simpson(robot: Robot, q0: np.ndarray, q1: np.ndarray, N: int,
                          check: bool = True) -> dict:
    """Build and solve; returns {'build', 'solve', 'iterations', 'duration', 'status',
    'usage20'} (with ``check``, the worst limit usage of its Hermite–Simpson
    interpolant at 20 samples per interval; else None)."""
    m = robot.model
    n = m.n
    vmax, amax, emax = m.velocity_limits(), m.acceleration_limits(), m.effort_limits()
    ascale = np.where(np.isfinite(amax), amax, 40.0)
    t0 = time.perf_counter()
    X = ca.SX.sym("x", 1 + 3 * n * (N + 1) + n * N)
    T = X[0]

    def node(k):
        i = 1 + 4 * n * k
        z = X[i:i + 3 * n]
        return z[:n], z[n:2 * n] * vmax, z[2 * n:] * ascale

    def mid(k):
        i = 1 + 4 * n * k + 3 * n
        return X[i:i + n] * ascale

    h = T / N
    g, lbg, ubg = [], [], []
    for k in range(N + 1):
        q, v, a = node(k)
        g.append(robot.functions.rnea(q, v, a) / emax)
        lbg.append(-np.ones(n))
        ubg.append(np.ones(n))
    for k in range(N):
        (qa, va, aa), (qb, vb, ab), am = node(k), node(k + 1), mid(k)
        vm = (va + vb) / 2 + h / 8 * (aa - ab)
        qm = (qa + qb) / 2 + h / 8 * (va - vb) + h**2 / 96 * (aa - 2 * am + ab)
        g += [(qb - qa - h / 6 * (va + 4 * vm + vb)) * N,
              (vb - va - h / 6 * (aa + 4 * am + ab)) / vmax * N,
              robot.functions.rnea(qm, vm, am) / emax, vm / vmax]
        lbg += [np.zeros(2 * n), -np.ones(n), -np.ones(n)]
        ubg += [np.zeros(2 * n), np.ones(n), np.ones(n)]
    opts = {"expand": True, "print_time": False, "ipopt.print_level": 0, "ipopt.sb": "yes"}
    solver = ca.nlpsol("plain", "ipopt", {"x": X, "f": T, "g": ca.vertcat(*g)}, opts)
    build = time.perf_counter() - t0

    lbx, ubx = np.full(X.shape[0], -np.inf), np.full(X.shape[0], np.inf)
    x0 = np.zeros(X.shape[0])
    lbx[0], ubx[0], x0[0] = 0.05, 10.0, 1.0
    lo = np.concatenate([m.lower(), -np.ones(n), -amax / ascale])
    hi = np.concatenate([m.upper(), np.ones(n), amax / ascale])
    d = q1 - q0
    for k in range(N + 1):
        i = 1 + 4 * n * k
        s = k / N
        lbx[i:i + 3 * n], ubx[i:i + 3 * n] = lo, hi
        x0[i:i + 3 * n] = np.concatenate([q0 + d * (3 * s**2 - 2 * s**3),
                                          d * (6 * s - 6 * s**2) / vmax,
                                          d * (6 - 12 * s) / ascale])
        if k < N:
            j = i + 3 * n
            lbx[j:j + n], ubx[j:j + n] = -amax / ascale, amax / ascale
            x0[j:j + n] = d * (6 - 12 * (k + 0.5) / N) / ascale
    for k, (q, fixed_v) in ((0, (q0, True)), (N, (q1, True))):
        i = 1 + 4 * n * k
        lbx[i:i + n] = ubx[i:i + n] = q
        if fixed_v:
            lbx[i + n:i + 2 * n] = ubx[i + n:i + 2 * n] = 0.0
    t1 = time.perf_counter()
    sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=np.concatenate(lbg), ubg=np.concatenate(ubg))
    stats = solver.stats()
    solve = time.perf_counter() - t1
    x = np.array(sol["x"]).ravel()
    Tf = x[0]
    out = {"build": build, "solve": solve, "iterations": int(stats["iter_count"]),
           "duration": float(Tf), "status": stats["return_status"], "usage20": None}
    if not check:
        return out
    from planner.collocation.schemes.hermite_simpson import HermiteSimpson
    from planner.limits import Limits
    from planner.trajectory import Trajectory

    Z = np.array([x[1 + 4 * n * k:1 + 4 * n * k + 3 * n] for k in range(N + 1)])
    Am = np.array([x[1 + 4 * n * k + 3 * n:1 + 4 * n * (k + 1)] for k in range(N)]) * ascale
    t = np.linspace(0.0, Tf, N + 1)
    qp = HermiteSimpson().position_ppoly(t, Z[:, :n], Z[:, n:2 * n] * vmax,
                                         Z[:, 2 * n:] * ascale, Am)
    traj = Trajectory(robot, qp, qp.derivative(1), qp.derivative(2), scheme="plain")
    out["usage20"] = traj.limit_usage(Limits.from_model(m), per_interval=20).worst
    return out

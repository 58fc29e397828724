r"""Jerk-limited time-optimal timing of a fixed joint path.

TOPPRA (:mod:`planner.retime`) holds the path acceleration ``sdd`` piecewise constant,
so its joint accelerations and efforts step. Here the timing ``s(t)`` of the same
:class:`~planner.retime.path.JointPath` is a direct collocation in time with states
``(s, sd, sdd)`` on ``N`` equal intervals of a free duration ``T`` and the path jerk
``u = s'''`` constant on each interval, integrated exactly:

.. math::
    s_{k+1} &= s_k + \dot s_k h + \ddot s_k h^2/2 + u_k h^3/6, \quad
    \dot s_{k+1} = \dot s_k + \ddot s_k h + u_k h^2/2, \quad
    \ddot s_{k+1} = \ddot s_k + u_k h .

The joint motion follows by the chain rule,

.. math::
    \dot q = q' \dot s, \quad \ddot q = q'' \dot s^2 + q' \ddot s, \quad
    \dddot q = q' u + 3 q'' \dot s \ddot s + q''' \dot s^3 ,

and the efforts are ``tau = rnea(q, qd, qdd)`` with their rate ``d tau/dt``
(:func:`planner.jerk.usage.effort_rate_expr`). At the check points of every interval
(its two ends, each with the interval's own jerk, and ``checks`` evenly spaced interior
points) the velocity, acceleration, jerk, effort and, when given, effort-rate bounds are
constraints, and ``sd >= 0``. The start and the end are at rest with zero acceleration.
IPOPT minimises ``T`` from TOPPRA's profile under the same velocity, acceleration and
effort limits (jerk ignored); the result is slower than TOPPRA's by the cost of the
jerk limit (and never faster, up to TOPPRA's own mesh error).

The solution is composed exactly (:mod:`planner.retime.jerk.compose`) and checked on a dense
grid; a limit exceeded between check points is tightened by its excess and the problem
re-solved from the last solution, as the TOPPRA retiming does.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from planner import interrupts
from planner.errors import InputError, NoSolutionError
from planner.jerk.usage import JerkUsage, dense_jerk_samples, effort_rate_expr, jerk_usage
from planner.limits import Limits
from planner.retime.coefficients import build_rows, compute_coefficients
from planner.retime.jerk.compose import compose
from planner.retime.jerk.margins import MARGIN, initial_factors, positive_bounds, tighten
from planner.retime.jerk.path_expr import path_derivatives_expr
from planner.retime.path import JointPath, make_gridpoints
from planner.retime.profile import node_times, run_toppra
from planner.robot import Robot
from planner.threads import limit_blas_threads
from planner.trajectory import LimitUsage, Samples, Trajectory, compute_limit_usage

DENSE = 20  # samples per piece of the dense check
MAX_ROUNDS = 4


@dataclass(eq=False)
class JerkRetimeStats:
    """Outcome of :func:`retime_jerk`.

    Attributes:
        duration: the jerk-limited minimum time [s].
        toppra_duration: TOPPRA's minimum time of the same path without the jerk and
            effort-rate limits [s] (the seed; a lower bound up to its own mesh error).
        status: IPOPT's return status of the last solve.
        iterations: IPOPT iterations, all solves together.
        solves: IPOPT solves (1 when no limit needed tightening).
        intervals: time intervals N.
        usage: dense-grid usage of position, velocity, acceleration and effort limits.
        jerk_usage: dense-grid usage of the jerk and (when given) effort-rate limits.
        times: node times [s], shape (N+1,); s, sd, sdd: the timing at the nodes;
            u: path jerk on each interval [1/s^3], shape (N,).
        toppra_time, build_time, solve_time: wall times [s].
        notes: what was done (tightened limits).
    """

    duration: float
    toppra_duration: float
    status: str
    iterations: int
    solves: int
    intervals: int
    usage: LimitUsage
    jerk_usage: JerkUsage
    times: np.ndarray
    s: np.ndarray
    sd: np.ndarray
    sdd: np.ndarray
    u: np.ndarray
    toppra_time: float
    build_time: float
    solve_time: float
    notes: list[str] = field(default_factory=list)



def toppra_seed(robot: Robot, path: JointPath, limits: Limits, gridpoints: int | None):
    """TOPPRA's profile at rest at both ends: (t, s, sd, sdd) at its gridpoints, sdd of
    the interval that starts there (shape (N+1,) each; the last sdd repeats), or a
    sentence when TOPPRA finds no timing."""
    s = make_gridpoints(path, gridpoints)
    margin = 1 - MARGIN
    seed_limits = Limits(limits.lower, limits.upper, limits.velocity * margin,
                         limits.acceleration * margin, limits.effort * margin)
    rows = build_rows(compute_coefficients(robot, path, s), seed_limits, None)
    profile = run_toppra(path, s, rows, 0.0, 0.0)
    if not profile.ok:
        return (f"no timing of the path respects the velocity, acceleration and effort "
                f"limits (TOPPRA: {profile.code})")
    t = node_times(s, profile.x)
    if not np.isfinite(t[-1]):
        return "no timing of the path respects the limits: TOPPRA stops on an interval"
    x = np.maximum(profile.x, 0.0)
    u = np.diff(x) / (2 * np.diff(s))
    return t, s, np.sqrt(x), np.append(u, u[-1])


def _seed_nodes(seed, N: int):
    """The seed sampled on N equal intervals in normalised time: (T, S, S1, S2, S3)."""
    t, s, sd, sdd = seed
    T = float(t[-1])
    tau = np.linspace(0.0, 1.0, N + 1)
    tt = tau * T
    i = np.clip(np.searchsorted(t, tt, side="right") - 1, 0, len(t) - 2)
    dt = tt - t[i]
    S = s[i] + sd[i] * dt + sdd[i] * dt**2 / 2
    S1 = T * (sd[i] + sdd[i] * dt)
    S2 = T**2 * sdd[i]
    S[-1], S1[[0, -1]], S2[[0, -1]] = 1.0, 0.0, 0.0
    S3 = np.diff(S2) * N
    return T, S, S1, S2, S3


class _Timing:
    """The NLP of one path, robot and set of check points (built once, solved per
    round with new bounds)."""

    def __init__(self, robot: Robot, path: JointPath, N: int, checks: int,
                 with_rate: bool) -> None:
        n = robot.n
        self.N, self.n = N, n
        s, s1, s2, s3, T = (ca.SX.sym(name) for name in ("s", "s1", "s2", "s3", "T"))
        q, qs, qss, qsss = path_derivatives_expr(path, s)
        sd, sdd, sddd = s1 / T, s2 / T**2, s3 / T**3
        qd = qs * sd
        qdd = qss * sd**2 + qs * sdd
        qddd = qs * sddd + 3 * qss * sd * sdd + qsss * sd**3
        tau = robot.functions.rnea(q, qd, qdd)
        rows = [s1, qd, qdd, qddd, tau]
        self.kinds = ["speed", "velocity", "acceleration", "jerk", "effort"]
        if with_rate:
            rows.append(effort_rate_expr(robot.functions.rnea, q, qd, qdd, qddd))
            self.kinds.append("effort_rate")
        point = ca.Function("point", [s, s1, s2, s3, T], [ca.vertcat(*rows)])
        theta = np.linspace(0.0, 1.0, checks + 2)
        self.points = N * len(theta)
        mapped = point.map(self.points, "serial")

        self.scale = ca.MX.sym("scale", 5)  # of T, S, S1, S2, S3
        nz = 1 + 3 * (N + 1) + N
        self.z = ca.MX.sym("z", nz)
        z = self.z
        T_ = z[0] * self.scale[0]
        S = z[1:N + 2].T * self.scale[1]
        S1 = z[N + 2:2 * N + 3].T * self.scale[2]
        S2 = z[2 * N + 3:3 * N + 4].T * self.scale[3]
        S3 = z[3 * N + 4:].T * self.scale[4]
        h = 1.0 / N
        dyn = [
            S[1:] - (S[:-1] + S1[:-1] * h + S2[:-1] * h**2 / 2 + S3 * h**3 / 6),
            S1[1:] - (S1[:-1] + S2[:-1] * h + S3 * h**2 / 2),
            S2[1:] - (S2[:-1] + S3 * h),
        ]
        Ps, P1, P2, P3 = [], [], [], []
        for th in theta:
            d = th * h
            Ps.append(S[:-1] + S1[:-1] * d + S2[:-1] * d**2 / 2 + S3 * d**3 / 6)
            P1.append(S1[:-1] + S2[:-1] * d + S3 * d**2 / 2)
            P2.append(S2[:-1] + S3 * d)
            P3.append(S3)
        values = mapped(ca.horzcat(*Ps), ca.horzcat(*P1), ca.horzcat(*P2), ca.horzcat(*P3),
                        ca.repmat(T_, 1, self.points))
        self.rows = values.shape[0]
        g = ca.vertcat(*(ca.vec(d.T) / self.scale[1 + m] for m, d in enumerate(dyn)),
                       ca.vec(values))
        self.n_dyn = 3 * N
        nlp = {"x": z, "p": self.scale, "f": z[0], "g": g}
        opts = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
                "ipopt.max_iter": 3000, "ipopt.tol": 1e-6, "ipopt.constr_viol_tol": 1e-9,
                "ipopt.acceptable_tol": 1e-4, "ipopt.mu_strategy": "monotone",
                "ipopt.mu_init": 1e-2}
        if with_rate:  # exact second derivatives of d tau/dt cost more than they save
            opts["ipopt.hessian_approximation"] = "limited-memory"
        limit_blas_threads()
        self.solver = ca.nlpsol("jerk_retime", "ipopt", nlp, opts)

    def row_bounds(self, bounds: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """g bounds: the dynamics (= 0), then per point the rows of each kind."""
        lo, hi = [0.0], [np.inf]  # speed >= 0
        for kind in self.kinds[1:]:
            b = bounds[kind]
            lo += list(-b)
            hi += list(b)
        lo_p = np.tile(lo, self.points)
        hi_p = np.tile(hi, self.points)
        zero = np.zeros(self.n_dyn)
        return np.concatenate([zero, lo_p]), np.concatenate([zero, hi_p])

    def solve(self, z0: np.ndarray, scale: np.ndarray, bounds: dict[str, np.ndarray]):
        N = self.N
        lbx = np.full(z0.size, -np.inf)
        ubx = np.full(z0.size, np.inf)
        lbx[0] = 1e-6 / scale[0]
        lbx[1:N + 2], ubx[1:N + 2] = 0.0, 1.0 / scale[1]
        for first in (1, N + 2, 2 * N + 3):  # rest at both ends with zero acceleration
            lbx[first] = ubx[first] = 0.0
        lbx[N + 1] = ubx[N + 1] = 1.0 / scale[1]
        lbx[2 * N + 2] = ubx[2 * N + 2] = 0.0
        lbx[3 * N + 3] = ubx[3 * N + 3] = 0.0
        lbx[N + 2:2 * N + 3] = 0.0  # sd >= 0 at the nodes
        lbg, ubg = self.row_bounds(bounds)
        with interrupts.noted():  # a signal is not turned into a solver status
            sol = self.solver(x0=z0, p=scale, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        stats = self.solver.stats()
        return np.asarray(sol["x"]).ravel(), stats


def _unpack(z: np.ndarray, scale: np.ndarray, N: int):
    T = z[0] * scale[0]
    S = z[1:N + 2] * scale[1]
    S1 = z[N + 2:2 * N + 3] * scale[2]
    S2 = z[2 * N + 3:3 * N + 4] * scale[3]
    S3 = z[3 * N + 4:] * scale[4]
    return T, S, S1 / T, S2 / T**2, S3 / T**3


class JerkTiming:
    """The jerk-limited timing of one path: TOPPRA's seed and the NLP, built once, then
    solved (:meth:`solve`) under bounds that the caller may tighten between solves, each
    solve warm from the last. A failure is returned (:attr:`failure`), never raised.

    Args: as :func:`retime_jerk` (without ``max_rounds``).

    Attributes:
        bounds: the true bounds by kind, each (n,); ``rate``: the effort-rate bounds or
            None.
        failure: why the seed or the last solve failed, '' while none did.
        status, iterations, solves: IPOPT's last status, all iterations, solves run.
    """

    def __init__(self, robot: Robot, path: JointPath, lower, upper, velocity, acceleration,
                 effort, jerk, effort_rate=None, *, intervals: int = 100, checks: int = 1,
                 gridpoints: int | None = None) -> None:
        n = robot.n
        if int(intervals) != intervals or intervals < 4:
            raise InputError(f"must be an integer >= 4, got {intervals}", key="intervals")
        if int(checks) != checks or checks < 0:
            raise InputError(f"must be an integer >= 0, got {checks}", key="checks")
        self.robot, self.path, self.N = robot, path, int(intervals)
        self.limits = Limits(np.asarray(lower, float), np.asarray(upper, float),
                             positive_bounds("velocity", velocity, n),
                             positive_bounds("acceleration", acceleration, n),
                             positive_bounds("effort", effort, n))
        lim = self.limits
        self.bounds = {"velocity": lim.velocity, "acceleration": lim.acceleration,
                       "effort": lim.effort, "jerk": positive_bounds("jerk", jerk, n)}
        self.rate = positive_bounds("effort_rate", effort_rate, n, allow_none=True)
        if self.rate is not None:
            self.bounds["effort_rate"] = self.rate
        self.failure, self.status, self.iterations, self.solves = "", "", 0, 0
        self.build_time = self.solve_time = 0.0
        started = time.perf_counter()
        self.seed = toppra_seed(robot, path, lim, gridpoints)
        self.toppra_time = time.perf_counter() - started
        if isinstance(self.seed, str):
            self.failure = self.seed
            return
        T0, S, S1, S2, S3 = _seed_nodes(self.seed, self.N)
        self.scale = np.array([T0, 1.0, max(np.max(np.abs(S1)), 1e-3),
                               max(np.max(np.abs(S2)), 1e-3), max(np.max(np.abs(S3)), 1e-3)])
        self.z = np.concatenate([[1.0], S / self.scale[1], S1 / self.scale[2],
                                 S2 / self.scale[3], S3 / self.scale[4]])
        self.nlp = _Timing(robot, path, self.N, int(checks), self.rate is not None)
        self.build_time = time.perf_counter() - started - self.toppra_time

    def solve(self, factors: dict[str, np.ndarray]):
        """One solve under ``bounds * factors`` (kind -> (n,)), warm from the last:
        ``(trajectory, usage, jerk_usage)`` on the module's dense grid, or None (with
        :attr:`failure`)."""
        if isinstance(self.seed, str):
            return None
        started = time.perf_counter()
        z, st = self.nlp.solve(self.z, self.scale,
                               {k: self.bounds[k] * factors[k] for k in self.bounds})
        self.solves += 1
        self.iterations += int(st.get("iter_count", 0))
        self.status = str(st.get("return_status"))
        self.solve_time += time.perf_counter() - started
        if not st.get("success", False):
            self.failure = (f"the jerk-limited timing did not converge: IPOPT {self.status} "
                            f"after {self.iterations} iterations")
            return None
        self.failure, self.z = "", z
        T, s, sd, sdd, u = _unpack(z, self.scale, self.N)
        self.nodes = (np.linspace(0.0, T, self.N + 1), s, sd, sdd, u)
        return _build_and_check(self.robot, self.path, self.limits, self.bounds, self.rate,
                                *self.nodes)

    def stats(self, traj: Trajectory, usage: LimitUsage, jusage: JerkUsage,
              notes: list[str]) -> JerkRetimeStats:
        t, s, sd, sdd, u = self.nodes
        return JerkRetimeStats(
            duration=traj.duration, toppra_duration=float(self.seed[0][-1]),
            status=self.status, iterations=self.iterations, solves=self.solves,
            intervals=self.N, usage=usage, jerk_usage=jusage, times=t, s=s, sd=sd,
            sdd=sdd, u=u, toppra_time=self.toppra_time, build_time=self.build_time,
            solve_time=self.solve_time, notes=notes)


def retime_jerk(robot: Robot, path: JointPath, lower, upper, velocity, acceleration, effort,
                jerk, effort_rate=None, *, intervals: int = 100, checks: int = 1,
                gridpoints: int | None = None,
                max_rounds: int = MAX_ROUNDS) -> tuple[Trajectory, JerkRetimeStats]:
    """The minimum-time jerk-limited timing of ``path``, at rest with zero acceleration
    at both ends (see the module docstring), as a library function: :class:`JerkTiming`
    solved until its own dense grid (:data:`DENSE` samples per piece) passes. (Planned
    from a scenario, the method object :class:`~planner.retime.jerk.method.JerkSolve`
    solves a :class:`JerkTiming` under the one check between points instead.)

    Args:
        robot: the arm.
        path: the geometric path (``s`` in [0, 1]).
        lower, upper: joint position bounds [rad or m], shape (n,) (the path must lie
            within them: :func:`planner.retime.path.build_path` checks it).
        velocity, acceleration, effort: |qd|, |qdd|, |tau| bounds, shape (n,) (inf: none,
            except for velocity and effort).
        jerk: |qddd| bounds [rad/s^3 or m/s^3], shape (n,) (inf: none).
        effort_rate: |d tau/dt| bounds [N m/s or N/s], shape (n,), or None.
        intervals: time intervals N of the collocation.
        checks: interior check points per interval (the ends are always checked).
        gridpoints: TOPPRA gridpoints of the seed (None: TOPPRA's default).
        max_rounds: solves with tightened limits before giving up.

    Returns:
        (trajectory, stats): the exact trajectory (scheme 'jerk_retime', node times at
        the collocation nodes; pieces are also split where s crosses a path knot) and
        the solve's statistics and dense-grid usage.

    Raises:
        InputError: malformed bounds or options.
        NoSolutionError: TOPPRA finds no timing, IPOPT fails, or a limit is still
            exceeded on the dense grid after ``max_rounds`` solves.
    """
    timing = JerkTiming(robot, path, lower, upper, velocity, acceleration, effort, jerk,
                        effort_rate, intervals=intervals, checks=checks, gridpoints=gridpoints)
    factors = initial_factors(timing.bounds, robot.n)
    notes: list[str] = []
    for solves in range(1, max_rounds + 1):
        checked = timing.solve(factors)
        if checked is None:
            raise NoSolutionError(timing.failure)
        traj, usage, jusage = checked
        used = {k: (usage.usage[k] if k in usage.usage else jusage.usage[k])
                for k in timing.bounds}
        if not tighten(factors, used, robot.joint_names, solves, notes):
            break
    else:
        raise NoSolutionError(f"the jerk-limited timing still exceeds a limit on the dense "
                              f"grid after {max_rounds} solves (worst usage "
                              f"{max(usage.worst, jusage.worst):.6g})")
    return traj, timing.stats(traj, usage, jusage, notes)


def _build_and_check(robot, path, limits, bounds, rate, t, s, sd, sdd, u):
    """The exact trajectory and its dense-grid usage (each piece's both ends included)."""
    pq = compose(path, t, s, sd, sdd, u)
    traj = Trajectory(robot, pq, pq.derivative(1), pq.derivative(2), scheme="jerk_retime",
                      node_times=t, ends=(path.waypoints[0], path.waypoints[-1]))
    dense = dense_jerk_samples(pq, DENSE)
    tau = robot.rnea_batch(dense.q, dense.qd, dense.qdd)
    usage = compute_limit_usage(Samples(dense.t, dense.q, dense.qd, dense.qdd, tau), limits,
                                DENSE)
    jusage = jerk_usage(dense, robot, bounds["jerk"], rate)
    return traj, usage, jusage


__all__ = ["JerkRetimeStats", "JerkTiming", "retime_jerk"]
